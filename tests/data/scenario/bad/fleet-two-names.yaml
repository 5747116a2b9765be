# expect: 6:12 robots.name two robots named 'a'
version: 1
people: [{name: alice, wears: ir, start: [1, 0]}, {name: bob, wears: ir, start: [3, 0]}]
robots:
  - {name: a, start: [0, 0, 0], follows: alice}
  - {name: a, start: [4, 0, 3.1], follows: bob}
