name: train_75_ecp
doc: >
  The thesis's 75-car train with stand-alone ECP brakes (section 6.2), against
  train_75_conventional.yaml, written as a train make-up (src/model/makeup.rs): 75 freight cars
  of 129 727.42 kg and 3 locomotives of 166 921.99 kg (thesis Table 3; 10 230 t) at 29.1 m/s on
  level tangent track; the make-up lays the brake pipe over the 78 vehicles (1059.5 m in 150
  elements, a car's tap at its middle), puts a coupler between neighbours and wires the ECP
  head end, trainline, end-of-train device and network. `brake: conventional` gives
  train_75_conventional.yaml's train. Full service at 5 s, release at 80 s (thesis section 6.2).
library: [pneumatic.yaml, ecp.yaml, conventional.yaml, overlay.yaml, brake_pipe.yaml, head_end.yaml, locomotive.yaml,
          vehicle.yaml, freight_cars.yaml, couplers.yaml]
train:
  brake: ecp                 # ecp | conventional | overlay: head end, trainline and cars
  speed: "29.1 m/s"
  vehicles:
    - {kind: unbraked_locomotive, count: 3}
    - {kind: freight_car, count: 75}   # ecp_freight_car
  coupler: coupler
  brake_pipe: {elements: 150}   # about 7.06 m per element, as the thesis's 150 for 78 vehicles
scenarios:
  stop:
    doc: Full service at 5 s, held until the train stops (the stopping distance).
    duration: "150 s"
    sample: "0.01 s"
    record: ["loco[*].body.*", "car[*].body.*", "coupler[*].front_gear.force", "car[*].brake.*brake_cylinder.p", "car[*].brake.*brake_cylinder.retarding_force", "pipe.p_*"]
    events:
      - {at: "5 s", set: {train.brake: 100}}
  default:
    doc: Full service at 5 s, release at 80 s, until the reservoirs have recharged.
    duration: "300 s"
    sample: "0.1 s"
    record: ["loco[*].body.*", "car[*].body.*", "coupler[*].front_gear.force", "car[*].brake.*brake_cylinder.p", "car[*].brake.*auxiliary_reservoir.p", "pipe.p_*"]
    events:
      - {at: "5 s", set: {train.brake: 100}}
      - {at: "80 s", set: {train.brake: 0}}
