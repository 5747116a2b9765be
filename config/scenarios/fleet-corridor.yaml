# SPDX-License-Identifier: Apache-2.0
# Two robots, two people, each beacon with a code of its own and each marker with its own id: the pairs meet
# head-on in a corridor and pass each other, keeping to their sides.
version: 1
name: fleet-corridor
description: two robots follow their own people, who meet head-on in a corridor and pass
duration_s: 30
bars: {rms_m: 0.25, reacquire_s: 1.0}
walls:
  - points: [[-2.0, -1.8], [16.0, -1.8]]
  - points: [[-2.0, 1.8], [16.0, 1.8]]
people:
  - name: alice
    wears: both
    blink_period_s: 0.5
    marker_id: 7
    start: [1.1, -0.7]
    path:
      - {pause_s: 2}
      - {to: [12.5, -0.7], speed_mps: 0.5}
      - {pause_s: 4}
  - name: bob
    wears: both
    blink_period_s: 0.7
    marker_id: 11
    start: [12.9, 0.7]
    path:
      - {pause_s: 2}
      - {to: [1.5, 0.7], speed_mps: 0.5}
      - {pause_s: 4}
robots:
  - {name: east, start: [0.0, -0.7, 0.0], follows: alice}
  - {name: west, start: [14.0, 0.7, 3.14159265], follows: bob}
