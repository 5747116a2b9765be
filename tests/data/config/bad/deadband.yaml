# expect: 5:15 follower.deadband_m must be smaller than follower.standoff_m
version: 1
follower:
  standoff_m: 0.5
  deadband_m: 0.6
