# SPDX-License-Identifier: Apache-2.0
# A second person, wearing the same kind of beacon and a marker with another id, walks beside the target for
# 10 s and then turns away: the robot keeps to the target.
version: 1
name: side-by-side
description: a second person walks beside the target for 10 s, then turns away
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
  - name: companion
    wears: both
    start: [1.1, 0.8]
    path:
      - {pause_s: 2}
      - {to: [6.1, 0.8], speed_mps: 0.5}
      - {to: [8.0, 4.5], speed_mps: 0.6}
      - {pause_s: 2}
