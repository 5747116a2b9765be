# expect: 4:15 follower.standoff_m a quoted string
version: 1
follower:
  standoff_m: "1.0"
