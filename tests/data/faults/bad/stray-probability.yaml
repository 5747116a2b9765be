# expect: 4:42 faults[0].probability not a parameter of bumper
version: 1
faults:
  - {kind: bumper, at_s: 1, probability: 0.5}
