# SPDX-License-Identifier: Apache-2.0
# The nominal intrinsics of the robot's fisheye cameras at 640x480: an equidistant lens with 100° from the
# centre to the image's side edge (about 200° across), the lens the simulated cameras have. Installed as
# /etc/followd/camera-front.yaml and camera-rear.yaml so that a new robot starts; replace each with its own
# camera's calibration (`followd calibrate fisheye`), which ranges are only as good as.
image_width: 640
image_height: 480
camera_name: fisheye-nominal
camera_matrix:
  rows: 3
  cols: 3
  data: [183.34649444186343, 0, 320, 0, 183.34649444186343, 240, 0, 0, 1]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0, 0, 0, 0]
