# SPDX-License-Identifier: Apache-2.0
# The person walks past a pillar and turns round it: the pillar comes between them and the robot, which
# loses sight of them and finds the pillar in its way; it follows their path round the pillar.
version: 1
name: pillar
description: the target walks round a pillar that hides them from the robot
duration_s: 36
bars: {reacquire_s: 3.0, rms_m: 0.6, walking_margin_m: 0.6, standing_driven_m: 1.2}
person:
  start: [1.1, 0.0]
  path:
    - {pause_s: 2}
    - {to: [5.6, 0.0], speed_mps: 0.6}
    - {to: [5.6, 1.6], speed_mps: 0.6}
    - {to: [3.8, 1.6], speed_mps: 0.6}
    - {to: [3.8, 6.5], speed_mps: 0.6}
    - {pause_s: 4}
pillars:
  - {at: [4.7, 0.8], radius_m: 0.35}
