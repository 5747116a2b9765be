# SPDX-License-Identifier: Apache-2.0
# followd on a laptop: every device is simulated (the simulated Kobuki on a pseudo-terminal, register models
# of the I2C chips, emulated cameras). These are the built-in defaults, spelled out.
version: 1
state_dir: "/tmp/followd"
kobuki:
  device: "sim"
imu:
  device: "sim"
lidar:
  device: "sim"
cameras:
  front:
    device: "sim"
  rear:
    device: "sim"
