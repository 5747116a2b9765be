# SPDX-License-Identifier: Apache-2.0
# A stranger (wearing nothing) crosses between the robot and the person it follows, hiding them from the
# cameras for a moment and standing in the lidar's beam nearer than them.
version: 1
name: crossing
description: a second person crosses between the robot and the target at 1.2 m/s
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
  - name: crosser
    wears: none
    start: [5.6, -3.0]
    path:
      - {pause_s: 10.0}
      - {to: [5.6, 3.0], speed_mps: 1.2}
      - {pause_s: 2}
      - {to: [9.0, 3.5], speed_mps: 1.2}
