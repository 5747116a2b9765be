# SPDX-License-Identifier: Apache-2.0
# Two pairs in one lane: the pair ahead walks slowly, the pair behind overtakes it on the left and walks on
# ahead in the left lane.
version: 1
name: fleet-overtake
description: one robot and its person overtake another pair on the left
duration_s: 34
bars: {rms_m: 0.25, reacquire_s: 1.0}
walls:
  - points: [[-4.0, -1.6], [20.0, -1.6]]
  - points: [[-4.0, 2.6], [20.0, 2.6]]
people:
  - name: slow
    wears: both
    blink_period_s: 0.5
    marker_id: 7
    start: [4.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [14.0, 0.0], speed_mps: 0.35}
  - name: fast
    wears: both
    blink_period_s: 0.7
    marker_id: 11
    start: [-1.9, 0.0]
    path:
      - {pause_s: 2}
      - {to: [1.5, 0.0], speed_mps: 0.6}
      - {to: [4.5, 1.4], speed_mps: 0.6}
      - {to: [17.0, 1.4], speed_mps: 0.6}
      - {pause_s: 2}
robots:
  - {name: ahead, start: [3.0, 0.0, 0.0], follows: slow}
  - {name: behind, start: [-3.0, 0.0, 0.0], follows: fast}
