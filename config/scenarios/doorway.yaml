# SPDX-License-Identifier: Apache-2.0
# A wall across the room with a 0.9 m door: the person walks through it and turns right, out of sight behind
# the wall; the robot passes the door
# without touching its frame.
version: 1
name: doorway
description: the target walks through a 0.9 m door in a wall and turns right behind it
duration_s: 30
bars: {reacquire_s: 3.0, rms_m: 0.6, walking_margin_m: 0.6, standing_driven_m: 1.2}
person:
  start: [1.1, 0.0]
  path:
    - {pause_s: 2}
    - {to: [5.5, 0.0], speed_mps: 0.6}
    - {to: [6.0, -1.5], speed_mps: 0.6}
    - {to: [6.0, -4.0], speed_mps: 0.6}
    - {pause_s: 4}
walls:
  - points: [[5.0, -6.0], [5.0, -0.45]]
  - points: [[5.0, 0.45], [5.0, 4.0]]
