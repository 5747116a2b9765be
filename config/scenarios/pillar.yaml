# SPDX-License-Identifier: Apache-2.0
# A round pillar stands in the middle of the way: the person walks round it, out of the cameras' sight for a
# while, and the robot follows their path round it instead of driving into it.
version: 1
name: pillar
description: the target walks round a pillar that hides them from the robot
duration_s: 30
bars: {reacquire_s: 3.0}
person:
  start: [1.1, 0.0]
  path:
    - {pause_s: 2}
    - {to: [4.4, 0.0], speed_mps: 0.6}
    - {to: [5.0, 0.8], speed_mps: 0.6}
    - {to: [6.0, 0.8], speed_mps: 0.6}
    - {to: [6.6, 0.0], speed_mps: 0.6}
    - {to: [10.0, 0.0], speed_mps: 0.6}
    - {pause_s: 4}
pillars:
  - {at: [5.5, 0.0], radius_m: 0.5}
