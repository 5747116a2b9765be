# expect: 4:43 faults[0].camera 'side': expected front or rear
version: 1
faults:
  - {kind: camera_stall, at_s: 1, camera: side}
