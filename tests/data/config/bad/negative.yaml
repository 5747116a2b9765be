# expect: 4:15 follower.deadband_m out of range
version: 1
follower:
  deadband_m: -0.1
