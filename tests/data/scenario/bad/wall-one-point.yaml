# expect: 5:13 walls.points expected a list of at least 2 [x, y] points
version: 1
person: {start: [1, 0], path: []}
walls:
  - points: [[0, 0]]
