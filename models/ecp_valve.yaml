name: ecp_valve
doc: >
  One ECP manifold valve (the auxiliary valve, thesis section 3.4) opening under its solenoid at
  0.5 s and closing at 3 s; it admits auxiliary-reservoir air into a 15 L receiver.
library: [pneumatic.yaml, ecp.yaml]
components:
  auxiliary_reservoir: {kind: auxiliary_reservoir}
  atmosphere: {kind: atmosphere}
  solenoid: {kind: signal_source, value: 0}
  valve: {kind: ecp_manifold_valve}
  receiver: {kind: reservoir, volume: "15 L", p0: "0 psig"}
connections:
  - [auxiliary_reservoir.port, valve.supply, valve.lower, valve.inlet]
  - [atmosphere.port, valve.atmosphere, valve.middle]
  - [solenoid.out, valve.command]
  - [valve.outlet, receiver.port]
scenarios:
  default:
    duration: "5 s"
    sample: "0.005 s"
    events:
      - {at: "0.5 s", set: {solenoid.value: 1}}
      - {at: "3 s", set: {solenoid.value: 0}}
