# expect: 6:10 start [x, y] must be finite
version: 1
name: nan-start
target: ir
person:
  start: [.nan, 0]
  path:
    - {pause_s: 1}
