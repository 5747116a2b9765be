# expect: 5:28 height_m inf is out of range [0, 20]
version: 1
person: {start: [1, 0], path: []}
lamps:
  - {at: [1, 1], height_m: .inf}
