# SPDX-License-Identifier: Apache-2.0
# A stranger wearing the same beacon (and a marker of another id) crosses between the robot and the person,
# 0.6 m in front of the person, at 1.0 m/s from the right, while both walk: for a moment the stranger hides
# the person and stands where the person was predicted to be. The robot keeps to its person.
version: 1
name: stranger-crossing
description: a stranger with the same beacon crosses 0.6 m in front of the person at 1.0 m/s, from the right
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
    start: [4.5, -3.0]
    path:
      - {pause_s: 7.0}
      - {to: [4.5, 3.0], speed_mps: 1.0}
      - {to: [3.0, 6.0], speed_mps: 1.0}
      - {pause_s: 2}
