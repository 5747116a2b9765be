# SPDX-License-Identifier: Apache-2.0
# followd on the robot: a ROCK64 on a Kobuki base with front and rear fisheye cameras, a BNO055 IMU and a
# LIDAR-Lite v3HP on I2C bus 1. Installed as /etc/followd/followd.yaml; put local changes in
# /etc/followd/followd.yaml.d/*.yaml so upgrades never touch them. Every key: followd.sample.yaml.
version: 1
state_dir: "/var/lib/followd"
status_file: "/run/followd/status.json"
detector: "ir"

kobuki:
  device: "/dev/kobuki"        # udev rule 60-followd.rules links the Kobuki's FTDI adapter here

imu:
  device: "/dev/i2c-1"
  address: 0x28
  mode: "imu"

lidar:
  device: "/dev/i2c-1"
  address: 0x62

cameras:
  front:
    device: "/dev/followd-cam-front"   # udev rule by USB port
    camera_info: "/etc/followd/camera-front.yaml"
    x_m: 0.10
    z_m: 0.45
  rear:
    device: "/dev/followd-cam-rear"
    camera_info: "/etc/followd/camera-rear.yaml"
    x_m: 0.06
    z_m: 0.45
    yaw_rad: 3.141592653589793

control:
  rate_hz: 50.0
  realtime_priority: 40
