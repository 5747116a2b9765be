# expect: 4:12 faults[0].kind unknown kind 'bumpr'
version: 1
faults:
  - {kind: bumpr, at_s: 3}
