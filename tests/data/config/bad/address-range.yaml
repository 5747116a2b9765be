# expect: 4:12 imu.address out of range
version: 1
imu:
  address: 0x80
