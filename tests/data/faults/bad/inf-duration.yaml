# expect: 4:41 faults[0].duration_s inf is out of range [0, 600]
version: 1
faults:
  - {kind: bumper, at_s: 1, duration_s: .inf}
