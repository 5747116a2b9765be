# expect: 4:26 faults[0].at_s nan is out of range [0, 604800]
version: 1
faults:
  - {kind: bumper, at_s: .nan}
