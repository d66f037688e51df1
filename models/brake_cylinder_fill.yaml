name: brake_cylinder_fill
doc: >
  An auxiliary reservoir fills a freight brake cylinder through the service orifice; at 30 s the
  service orifice closes and the exhaust opens, and the cylinder vents (thesis eq. 13-19, Table 2).
library: [pneumatic.yaml]
components:
  auxiliary_reservoir: {kind: auxiliary_reservoir}
  service: {kind: cylinder_from_auxiliary}
  brake_cylinder: {kind: freight_brake_cylinder}
  exhaust: {kind: cylinder_exhaust, open: 0}
  atmosphere: {kind: atmosphere}
connections:
  - [auxiliary_reservoir.port, service.a]
  - [service.b, brake_cylinder.port, exhaust.a]
  - [exhaust.b, atmosphere.port]
scenarios:
  default:
    duration: "60 s"
    sample: "0.05 s"
    events:
      - at: "30 s"
        set: {service.open: 0, exhaust.open: 1}
