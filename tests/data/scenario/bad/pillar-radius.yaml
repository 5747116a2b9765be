# expect: 5:28 radius_m -1 is out of range [0.01, 10]
version: 1
person: {start: [1, 0], path: []}
pillars:
  - {at: [3, 0], radius_m: -1}
