# expect: 5:3 person.speed unknown key
version: 1
person:
  start: [1, 0]
  speed: 3
  path: []
