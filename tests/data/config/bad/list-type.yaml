# expect: 6:14 cameras.rear.mapping.range expected a list
version: 1
cameras:
  rear:
    mapping:
      range: 3
