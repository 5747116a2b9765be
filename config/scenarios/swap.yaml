# SPDX-License-Identifier: Apache-2.0
# The person and a stranger wearing the same beacon (and a marker of another id) walk diagonals that cross
# 1 s apart (the person first, the stranger 0.5 m behind on their own diagonal): they swap sides in front
# of the robot.
version: 1
name: swap
description: the person and a stranger with the same beacon walk diagonals that cross, swapping sides
duration_s: 24
bars: {rms_m: 0.25, reacquire_s: 1.0, walking_margin_m: 0.35}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.7]
    path:
      - {pause_s: 2}
      - {to: [7.1, -1.3], speed_mps: 0.55}
      - {to: [10.0, -1.3], speed_mps: 0.5}
      - {pause_s: 3}
  - name: stranger
    wears: both
    start: [1.1, -1.3]
    path:
      - {pause_s: 3}
      - {to: [7.6, 0.7], speed_mps: 0.55}
      - {to: [11.0, 0.7], speed_mps: 0.5}
      - {pause_s: 2}
