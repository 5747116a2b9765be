# SPDX-License-Identifier: Apache-2.0
# A wearer of the same beacon (and a marker of another id) overtakes the robot and the person from behind,
# passing beside the robot, between it and the person, and on ahead of the person in their direction.
version: 1
name: overtake
description: a stranger with the same beacon overtakes from behind, passing between the robot and the person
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
    start: [-3.0, 0.8]
    path:
      - {pause_s: 4}
      - {to: [3.0, 0.8], speed_mps: 1.3}
      - {to: [4.5, 0.0], speed_mps: 1.3}
      - {to: [7.0, -1.3], speed_mps: 1.3}
      - {to: [14.0, -1.3], speed_mps: 1.3}
