# expect: 4:18 follower.max_speed_mps out of range
version: 1
follower:
  max_speed_mps: 2.0
