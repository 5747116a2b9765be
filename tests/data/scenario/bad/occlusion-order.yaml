# expect: 6:32 occlusions.to_s ends before from_s
version: 1
person:
  start: [1, 0]
  path: []
occlusions: [{from_s: 5, to_s: 2}]
