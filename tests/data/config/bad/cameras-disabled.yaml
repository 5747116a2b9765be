# expect: 7:13 cameras.rear.device both cameras are disabled
version: 1
cameras:
  front:
    device: disabled
  rear:
    device: disabled
