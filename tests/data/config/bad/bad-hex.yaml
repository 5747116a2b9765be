# expect: 4:12 imu.address expected an integer
version: 1
imu:
  address: 0xZZ
