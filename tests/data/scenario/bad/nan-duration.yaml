# expect: 2:13 duration_s nan is out of range [1, 3600]
duration_s: .nan
version: 1
person:
  start: [1, 0]
  path: []
