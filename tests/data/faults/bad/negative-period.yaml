# expect: 4:40 faults[0].every_s -1 is out of range [0.1, 604800]
version: 1
faults:
  - {kind: bumper, from_s: 1, every_s: -1}
