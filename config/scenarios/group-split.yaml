# SPDX-License-Identifier: Apache-2.0
# Three wearers of the same beacon (the others with markers of other ids) walk together, the person in the
# middle, then split three ways: the person bears right across the path of the one who walked on their right.
version: 1
name: group-split
description: three wearers of the same beacon walk together, then split three ways
duration_s: 26
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [5.0, 0.0], speed_mps: 0.5}
      - {to: [8.0, -3.0], speed_mps: 0.5}
      - {to: [10.0, -3.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: left
    wears: both
    start: [1.2, 0.7]
    path:
      - {pause_s: 2}
      - {to: [5.1, 0.7], speed_mps: 0.5}
      - {to: [7.0, 4.0], speed_mps: 0.6}
      - {pause_s: 2}
  - name: right
    wears: both
    start: [1.2, -0.7]
    path:
      - {pause_s: 2}
      - {to: [5.1, -0.7], speed_mps: 0.5}
      - {to: [11.0, -0.7], speed_mps: 0.7}
      - {pause_s: 2}
