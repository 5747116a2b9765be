# expect: 2:1 kobki unknown key
kobki:
  device: sim
version: 1
