# expect: 1:1 version missing
control:
  rate_hz: 50
