# expect: 5:3 follower.standoff_m duplicate key
version: 1
follower:
  standoff_m: 1.0
  standoff_m: 1.5
