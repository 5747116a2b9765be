# expect: 6:16 cameras.front.mapping.bearing expected 3 numbers
version: 1
cameras:
  front:
    mapping:
      bearing: [1.0, 2.0]
