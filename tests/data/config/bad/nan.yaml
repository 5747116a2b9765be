# expect: 4:13 follower.kp_range must be finite
version: 1
follower:
  kp_range: .nan
