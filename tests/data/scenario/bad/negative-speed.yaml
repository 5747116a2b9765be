# expect: 7:31 speed_mps -1 is out of range [0.05, 5]
version: 1
target: ir
person:
  start: [1, 0]
  path:
    - {to: [2, 0], speed_mps: -1}
