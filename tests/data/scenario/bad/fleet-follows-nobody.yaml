# expect: 5:42 robots.follows expected the name of one of people: ('carol' is none)
version: 1
people: [{name: alice, wears: ir, start: [1, 0]}]
robots:
  - {name: a, start: [0, 0, 0], follows: carol}
