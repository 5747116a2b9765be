# SPDX-License-Identifier: Apache-2.0
# Two pairs walk toward one door in a wall, side by side; one pair goes through first, the other waits its
# turn and follows through.
version: 1
name: fleet-door
description: two robots follow their people through one door in turn
duration_s: 36
bars: {rms_m: 0.25, reacquire_s: 1.0, walking_margin_m: 0.3}
walls:
  - points: [[7.0, -5.0], [7.0, -0.6]]
  - points: [[7.0, 0.6], [7.0, 5.0]]
people:
  - name: first
    wears: both
    blink_period_s: 0.5
    marker_id: 7
    start: [1.1, -1.0]
    path:
      - {pause_s: 2}
      - {to: [5.5, -0.2], speed_mps: 0.5}
      - {to: [8.5, 0.0], speed_mps: 0.5}
      - {to: [12.0, -1.5], speed_mps: 0.5}
      - {pause_s: 3}
  - name: second
    wears: both
    blink_period_s: 0.7
    marker_id: 11
    start: [1.1, 1.0]
    path:
      - {pause_s: 2}
      - {to: [4.0, 1.6], speed_mps: 0.5}
      - {pause_s: 7}
      - {to: [5.5, 0.2], speed_mps: 0.5}
      - {to: [8.5, 0.0], speed_mps: 0.5}
      - {to: [12.0, 1.5], speed_mps: 0.5}
      - {pause_s: 3}
robots:
  - {name: one, start: [0.0, -1.0, 0.0], follows: first}
  - {name: two, start: [0.0, 1.0, 0.0], follows: second}
