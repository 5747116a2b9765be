# expect: 5:12 robots.name expected a name of letters, digits, - and _
version: 1
people: [{name: alice, wears: ir, start: [1, 0]}]
robots:
  - {name: "../a", start: [0, 0, 0], follows: alice}
