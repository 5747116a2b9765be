# SPDX-License-Identifier: Apache-2.0
# The soak's fault plan: a fault every minute of the patrol, cycling through every kind, from half a minute
# in. `followd sim --scenario patrol --faults config/faults/soak.yaml`; scripts/soak runs it in real time.
version: 1
cycle:
  every_s: 60
  from_s: 30
  faults:
    - {kind: kobuki_unplug, duration_s: 2}
    - {kind: i2c_nak, device: imu, duration_s: 1}
    - {kind: camera_stall, camera: front, duration_s: 2}
    - {kind: bumper, duration_s: 0.5}
    - {kind: i2c_timeout, device: lidar, duration_s: 1}
    - {kind: camera_corrupt, camera: front, duration_s: 1}
    - {kind: kobuki_silence, duration_s: 1}
    - {kind: lidar_stuck, duration_s: 1}
    - {kind: sighup}
    - {kind: camera_unplug, camera: rear, duration_s: 2}
    - {kind: battery_low, duration_s: 3}
    - {kind: i2c_flips, device: imu, duration_s: 1, probability: 0.02}
    - {kind: kobuki_corrupt, duration_s: 1, probability: 0.02}
    - {kind: sighup_invalid}
    - {kind: i2c_gone, device: imu, duration_s: 2}
    - {kind: occlusion, duration_s: 1.5}
    - {kind: battery_dangerous, duration_s: 3}
    - {kind: camera_unplug, camera: front, duration_s: 2}
    - {kind: i2c_nak, device: lidar, duration_s: 1}
    - {kind: camera_stall, camera: rear, duration_s: 2}
