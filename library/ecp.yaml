doc: >
  The ECP manifold (thesis section 3, eq. 21-52, Table 2): four valves, each a three-way solenoid
  pilot fed from the auxiliary reservoir, a variable pilot chamber, a quasi-static piston and a
  stroke-dependent passage.
parts:
  ecp_manifold_valve:
    doc: >
      One manifold valve. Ports: `supply` (auxiliary reservoir: feeds the pilot, acts on the lower
      piston face), `atmosphere` (pilot exhaust, middle face), `command` (solenoid signal),
      `inlet`/`outlet` (the passage the piston opens).
    parameters:
      pilot_area: {dim: area, value: "0.0314 cm2", source: "thesis Table 2, auxiliary reservoir to upper chamber area (vent, auxiliary, emergency valves)"}
      exhaust_area: {dim: area, value: "0.0314 cm2", source: "not in the thesis (it omits the pilot vent); taken equal to the pilot orifice"}
      initial_volume: {dim: volume, value: "7.6 cm3", source: "thesis Table 2, initial volume of the upper chamber"}
      upper_area: {dim: area, value: "0.5 cm2", source: "thesis Table 2, upper chamber frontal area"}
      lower_area: {dim: area, value: "0.085 cm2", source: "thesis Table 2, lower chamber frontal area"}
      middle_area: {dim: area, value: "0.415 cm2", source: "not in the thesis; taken as upper minus lower area (stepped piston whose annulus sees atmosphere), so the valve is shut at rest"}
      spring_rate: {dim: stiffness, value: "3500 N/m", source: "thesis Table 2, stiffness of the piston spring in the ECP valves"}
      preload: {dim: force, value: "0 N", source: "thesis eq. 24 keeps L but gives no value; taken as zero"}
      passage_diameter: {dim: length, value: "0.5 cm", source: "thesis Table 2, passage diameter (vent, auxiliary, emergency)"}
      max_stroke: {dim: length, value: "0.15 cm", source: "thesis Table 2, maximum displacement (vent, auxiliary, emergency)"}
      open_at_rest: {dim: none, value: 0, source: "thesis eq. 35, 43, 52: passage area pi D x"}
    components:
      pilot: {kind: solenoid_pilot, supply_area: $pilot_area, exhaust_area: $exhaust_area}
      chamber: {kind: chamber, initial_volume: $initial_volume, area: $upper_area}
      piston:
        kind: valve_piston
        upper_area: $upper_area
        middle_area: $middle_area
        lower_area: $lower_area
        spring_rate: $spring_rate
        preload: $preload
        max_stroke: $max_stroke
      passage: {kind: valve_passage, diameter: $passage_diameter, max_stroke: $max_stroke, open_at_rest: $open_at_rest}
    connections:
      - [pilot.outlet, chamber.port, piston.upper]
      - [piston.stroke, chamber.stroke, passage.stroke]
    ports:
      supply: pilot.supply
      lower: piston.lower
      atmosphere: pilot.exhaust
      middle: piston.middle
      command: pilot.command
      inlet: passage.a
      outlet: passage.b
