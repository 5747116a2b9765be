# expect: 4:12 control.rate_hz expected a number
version: 1
control:
  rate_hz: fast
