# expect: 4:11 kobuki.device expected a device path
version: 1
kobuki:
  device: ttyUSB0
