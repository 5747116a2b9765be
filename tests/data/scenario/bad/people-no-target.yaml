# expect: 2:1 person missing: expected person: {start, path}, or a people: entry with target: true
version: 1
people:
  - name: stranger
    start: [2, 2]
