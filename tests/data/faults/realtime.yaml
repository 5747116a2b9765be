# SPDX-License-Identifier: Apache-2.0
# A short plan for the real-time fault test (tests/system/soak_test.cpp): one fault of each device in turn.
version: 1
faults:
  - {kind: bumper, at_s: 5, duration_s: 0.5}
  - {kind: kobuki_unplug, at_s: 8, duration_s: 2}
  - {kind: sighup_invalid, at_s: 14}
  - {kind: sighup, at_s: 15}
  - {kind: camera_stall, camera: front, at_s: 17, duration_s: 2}
  - {kind: i2c_nak, device: imu, at_s: 22, duration_s: 1}
  - {kind: lidar_stuck, at_s: 22, duration_s: 1}
