doc: >
  The freight brake pipe (thesis section 1.1, Table 1). Length, element count and taps belong to
  the train being modelled, so a model sets them: e.g. the thesis's 78-vehicle train is
  `length: "1059.5 m"`, `elements: 150` (Table 3).
parts:
  freight_brake_pipe:
    kind: brake_pipe
    parameters:
      diameter: {value: "3.246 cm", source: "thesis Table 1, brake pipe diameter (1-1/4 in schedule 80 bore, REFERENCES.md)"}
      viscosity: {value: "1.95e-5 Pa s", source: "thesis Table 1, air viscosity at 300 K"}
      p0: {value: "90 psig", source: "thesis Table 1, operating brake-pipe pressure"}
