# expect: 4:29 faults[0].colour unknown key
version: 1
faults:
  - {kind: bumper, at_s: 1, colour: red}
