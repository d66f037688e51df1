doc: >
  Pneumatic parts of a freight car's brake (thesis Table 2). Every value carries its unit and source.
  The primitive kinds themselves (reservoir, orifice, chamber, ...) need no entry here: models may
  use them directly with `kind: reservoir`.
parts:
  auxiliary_reservoir:
    kind: reservoir
    parameters:
      volume: {value: "40967 cm3", source: "thesis Table 2, auxiliary reservoir volume"}
      piping_volume: {value: "4439.1 cm3", source: "thesis Table 2, auxiliary reservoir to brake valve piping plus quick-service volume"}
      p0: {value: "90 psig", source: "thesis Table 1, operating pressure"}
  emergency_reservoir:
    kind: reservoir
    parameters:
      volume: {value: "57354 cm3", source: "thesis Table 2, emergency reservoir volume"}
      piping_volume: {value: "3186.6 cm3", source: "thesis Table 2, emergency reservoir to brake valve piping"}
      p0: {value: "90 psig", source: "thesis Table 1, operating pressure"}
  freight_brake_cylinder:
    kind: brake_cylinder
    parameters:
      piston_area: {value: "506.7 cm2", source: "thesis Table 2, brake piston effective frontal area"}
      spring_rate: {value: "14593 N/m", source: "thesis Table 2, brake cylinder spring stiffness"}
      dead_volume: {value: "4839.3 cm3", source: "thesis Table 2, brake cylinder piping volume"}
      swept_volume: {value: "10296 cm3", source: "thesis Table 2, maximum swept volume (stroke 20.3 cm = 8 in to shoe contact)"}
      friction: {value: "0 N", source: "thesis eq. 17 keeps f_f but gives no value; taken as zero"}
      leverage: {value: 10, source: "thesis Table 2, rigging leverage 10:1"}
      efficiency: {value: 0.65, source: "thesis Table 2, rigging efficiency at full service"}
      shoe_friction: {value: 0.35, source: "thesis Table 2, shoe/wheel friction coefficient"}
  cylinder_from_auxiliary:
    kind: orifice
    parameters:
      area: {value: "0.0236 cm2", source: "thesis Table 2, brake cylinder and auxiliary reservoir equivalent area"}
  cylinder_from_emergency:
    kind: orifice
    parameters:
      area: {value: "0.0400 cm2", source: "thesis Table 2, brake cylinder and emergency reservoir equivalent area"}
  cylinder_exhaust:
    kind: orifice
    parameters:
      area: {value: "0.0446 cm2", source: "thesis Table 2, brake cylinder and atmosphere equivalent area"}
  auxiliary_charging:
    kind: orifice
    parameters:
      area: {value: "0.0201 cm2", source: "thesis Table 2, auxiliary reservoir and brake pipe equivalent area"}
