# expect: 4:5 faults[0].device missing: expected imu or lidar
version: 1
faults:
  - {kind: i2c_nak, at_s: 1}
