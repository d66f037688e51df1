name: two_reservoirs
doc: Two reservoirs equalise through an orifice (thesis eq. A3, 15).
library: [pneumatic.yaml]
components:
  tank_a: {kind: reservoir, volume: "40 L", p0: "90 psig"}
  tank_b: {kind: reservoir, volume: "20 L", p0: "0 psig"}
  restriction: {kind: orifice, area: "0.0201 cm2"}
connections:
  - [tank_a.port, restriction.a]
  - [restriction.b, tank_b.port]
scenarios:
  default:
    duration: "120 s"
    sample: "0.1 s"
