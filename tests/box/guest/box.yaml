# SPDX-License-Identifier: Apache-2.0
# The box's wiring: what a robot's owner would put in /etc/followd/followd.yaml.d/ for this board. The
# devices keep the package's names (/dev/kobuki and /dev/followd-cam-* from udev, /dev/i2c-1); vivid offers
# no MJPEG, so the cameras stream YUYV, and 640x480 at 25 Hz at most.
version: 1
cameras:
  front:
    pixel_format: "yuyv"
    fps_hz: 25
  rear:
    pixel_format: "yuyv"
    fps_hz: 25
