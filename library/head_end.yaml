doc: >
  The head end of the brake pipe for ECP operation: the locomotive main reservoir and the feed
  valve that keeps the pipe at the operating pressure so it recharges the cars' reservoirs
  (thesis section 2.3, Table 1). The full 26C automatic brake valve belongs with the conventional
  brake.
parts:
  main_reservoir:
    kind: supply
    parameters:
      pressure: {value: "138 psig", source: "thesis Table 1, main reservoir pressure; held by the compressor governor, so modelled as a source"}
  head_end_feed_valve:
    kind: feed_valve
    parameters:
      setpoint: {value: "90 psig", source: "thesis Table 1, operating brake-pipe pressure"}
      max_area: {value: "1.27 cm2", source: "our choice: a 1/2 in (12.7 mm) bore relay-valve supply port, fully open"}
      band: {value: "1 psi", source: "our choice: proportional band of the regulating valve"}
