# expect: 5:22 robots.start expected [x, y, yaw] (metres, metres, radians)
version: 1
people: [{name: alice, wears: ir, start: [1, 0]}]
robots:
  - {name: a, start: [0, 0], follows: alice}
