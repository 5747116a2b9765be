# expect: 3:58 people.target a fleet's robots name whom they follow (robots: follows:)
version: 1
people: [{name: alice, wears: ir, start: [1, 0], target: true}]
robots:
  - {name: a, start: [0, 0, 0], follows: alice}
