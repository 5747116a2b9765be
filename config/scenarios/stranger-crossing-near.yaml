# SPDX-License-Identifier: Apache-2.0
# A stranger wearing the same beacon (and a marker of another id) crosses between the robot and the person,
# 0.3 m in front of the person, at 1.5 m/s from the left, while both walk.
version: 1
name: stranger-crossing-near
description: a stranger with the same beacon crosses 0.3 m in front of the person at 1.5 m/s, from the left
duration_s: 26
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [10.0, 0.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: stranger
    wears: both
    start: [6.8, 3.0]
    path:
      - {pause_s: 12.0}
      - {to: [6.8, -3.0], speed_mps: 1.5}
      - {to: [9.0, -5.0], speed_mps: 1.5}
      - {pause_s: 2}
