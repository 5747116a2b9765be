# expect: 3:61 marker_id expected a whole number
version: 1
people: [{name: alice, wears: ir, start: [1, 0], marker_id: 1.5}]
robots:
  - {name: a, start: [0, 0, 0], follows: alice}
