# expect: 4:5 faults[0].at_s missing: give at_s or every_s
version: 1
faults:
  - {kind: bumper}
