# expect: 6:12 start [x, y] must be finite and within 500 m of the origin
version: 1
person: {start: [1, 0], path: []}
people:
  - name: stranger
    start: [.nan, 2]
