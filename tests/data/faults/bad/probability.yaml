# expect: 4:56 faults[0].probability 2 is out of range [1e-06, 1]
version: 1
faults:
  - {kind: i2c_nak, device: imu, at_s: 1, probability: 2}
