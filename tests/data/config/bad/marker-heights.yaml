# expect: 4:17 aruco.min_height_m must be smaller than aruco.max_height_m
version: 1
aruco:
  min_height_m: 1.5
  max_height_m: 1.2
