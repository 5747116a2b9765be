# expect: 7:11 people.loop a looping path must end at its start
version: 1
person: {start: [1, 0], path: []}
people:
  - name: stranger
    start: [2, 2]
    loop: true
    path:
      - {to: [3, 3], speed_mps: 1}
