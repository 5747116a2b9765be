# expect: 3:7 name expected a string
version: 1
name: [a, b]
person:
  start: [1, 0]
  path: []
