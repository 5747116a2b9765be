# expect: 6:12 people.wears expected ir, aruco, both or none
version: 1
person: {start: [1, 0], path: []}
people:
  - name: stranger
    wears: hat
    start: [2, 2]
