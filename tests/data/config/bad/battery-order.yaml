# expect: 4:18 kobuki.battery_low_v battery levels
version: 1
kobuki:
  battery_low_v: 17.0
