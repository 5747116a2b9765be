# expect: 4:11 kobuki.device cannot be disabled
version: 1
kobuki:
  device: disabled
