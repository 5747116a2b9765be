# SPDX-License-Identifier: Apache-2.0
# A stranger wearing the same beacon (and a marker of another id) crosses between the robot and the person,
# 0.9 m in front of the person walking at 0.6 m/s (just ahead of the robot, which keeps about 1.3 m), at
# 0.8 m/s from the right. (A metre in front of a slower person is where the robot itself stands.)
version: 1
name: stranger-crossing-far
description: a stranger with the same beacon crosses 0.9 m in front of the person at 0.8 m/s, just ahead of the robot
duration_s: 24
bars: {rms_m: 0.25, reacquire_s: 1.0, walking_margin_m: 0.35}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [12.5, 0.0], speed_mps: 0.6}
      - {pause_s: 3}
  - name: stranger
    wears: both
    start: [6.2, -3.0]
    path:
      - {pause_s: 8.25}
      - {to: [6.2, 3.0], speed_mps: 0.8}
      - {to: [5.0, 6.0], speed_mps: 0.8}
      - {pause_s: 2}
