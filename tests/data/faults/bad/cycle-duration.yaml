# expect: 6:34 cycle.faults[0].duration_s longer than cycle.every_s
version: 1
cycle:
  every_s: 2
  faults:
    - {kind: bumper, duration_s: 3}
