# expect: 7:12 to [x, y] must be finite
version: 1
target: ir
person:
  start: [1, 0]
  path:
    - {to: [1e308, 0], speed_mps: 0.5}
