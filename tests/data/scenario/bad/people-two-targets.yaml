# expect: 5:13 people.target the scenario has its target already (one person: or target: true)
version: 1
person: {start: [1, 0], path: []}
people:
  - target: true
    start: [2, 2]
