# SPDX-License-Identifier: Apache-2.0
# Three robots follow three people who walk together as a group, abreast, then split three ways.
version: 1
name: fleet-group-split
description: three people walk as a group, each followed by a robot, then split three ways
duration_s: 30
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: left
    wears: both
    blink_period_s: 0.5
    marker_id: 7
    start: [1.1, 1.2]
    path:
      - {pause_s: 2}
      - {to: [5.0, 1.2], speed_mps: 0.5}
      - {to: [8.0, 5.0], speed_mps: 0.5}
      - {to: [9.0, 8.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: middle
    wears: both
    blink_period_s: 0.7
    marker_id: 11
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [11.0, 0.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: right
    wears: both
    blink_period_s: 0.9
    marker_id: 13
    start: [1.1, -1.2]
    path:
      - {pause_s: 2}
      - {to: [5.0, -1.2], speed_mps: 0.5}
      - {to: [8.0, -5.0], speed_mps: 0.5}
      - {to: [9.0, -8.0], speed_mps: 0.5}
      - {pause_s: 3}
robots:
  - {name: l, start: [0.0, 1.2, 0.0], follows: left}
  - {name: m, start: [0.0, 0.0, 0.0], follows: middle}
  - {name: r, start: [0.0, -1.2, 0.0], follows: right}
