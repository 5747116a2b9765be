# SPDX-License-Identifier: Apache-2.0
# A corridor 1.0 m wide turns left: the person turns the corner and is out of sight until the robot rounds
# it, which it does along the person's path, not across the corner's edge.
version: 1
name: corner
description: the target turns a corridor's corner and is out of sight until the robot rounds it
duration_s: 32
bars: {reacquire_s: 3.0, rms_m: 0.6, walking_margin_m: 0.6, standing_driven_m: 1.2}
person:
  start: [1.1, 0.0]
  path:
    - {pause_s: 2}
    - {to: [5.1, 0.0], speed_mps: 0.6}
    - {to: [5.1, 7.0], speed_mps: 0.6}
    - {pause_s: 4}
walls:
  - points: [[-1.5, -0.5], [5.6, -0.5], [5.6, 9.0]]  # the outer wall
  - points: [[-1.5, 0.5], [4.6, 0.5], [4.6, 9.0]]    # the inner wall and its corner
