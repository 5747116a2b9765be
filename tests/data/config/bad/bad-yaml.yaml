# expect: 4:8 - YAML syntax error
version: 1
follower: {standoff_m: 1.0
control:
  rate_hz: 50
