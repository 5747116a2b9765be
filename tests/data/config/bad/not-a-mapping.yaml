# expect: 2:1 - expected a mapping at the top level
- version
- 1
