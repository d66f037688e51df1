name: ecp_single_car
doc: >
  One ECP car on a regulated 90 psig brake-pipe supply, its command from a head-end unit through
  the trainline: a staircase of brake commands, release, then emergency.
library: [pneumatic.yaml, ecp.yaml]
components:
  heu: {kind: head_end_unit}
  trainline: {kind: trainline}
  brake_pipe: {kind: supply, pressure: "90 psig"}
  car: {kind: ecp_car}
  eot: {kind: end_of_train_device}
  network: {kind: ecp_network, cars: 1, quorum: 1}   # one car: no others to agree with
connections:
  - [heu.tbc, trainline.input]
  - [trainline.output, car.tbc]
  - [brake_pipe.port, car.brake_pipe]
  - [eot.beacon, car.beacon]
  - [car.beacon_lost, "network.loss[0]"]
  - [network.critical_loss, car.critical_loss, heu.critical_loss]
scenarios:
  default:
    duration: "80 s"
    sample: "0.05 s"
    events:
      - {at: "1 s", set: {heu.tbc_percent: 15}}
      - {at: "11 s", set: {heu.tbc_percent: 40}}
      - {at: "21 s", set: {heu.tbc_percent: 70}}
      - {at: "31 s", set: {heu.tbc_percent: 100}}
      - {at: "41 s", set: {heu.tbc_percent: 50}}
      - {at: "51 s", set: {heu.tbc_percent: 0}}
      - {at: "61 s", set: {heu.tbc_percent: 120}}
  eot_failure:
    doc: The end-of-train device falls silent at 10.5 s; the car applies emergency after 3 missed beacons.
    duration: "30 s"
    sample: "0.05 s"
    events:
      - {at: "10.5 s", set: {eot.healthy: 0}}
