# expect: 6:16 cameras.front.mapping.enabled do not both have 3 coefficients
version: 1
cameras:
  front:
    mapping:
      enabled: true
      bearing: [0.0, 1.0, 0.0]
