# expect: 4:3 follower.standof_m did you mean 'follower.standoff_m'
version: 1
follower:
  standof_m: 1.2
