# SPDX-License-Identifier: Apache-2.0
# The person turns round the end of a wall on their left while a stranger wearing the same beacon (and a
# marker of another id) stands near that corner, beyond it: the person is out of sight for a moment, the
# stranger in view where they vanished.
version: 1
name: corner-stranger
description: the person turns round a wall's end while a stranger with the same beacon stands at the corner
duration_s: 30
bars: {rms_m: 0.25, reacquire_s: 1.0, walking_margin_m: 0.4}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [6.6, 0.0], speed_mps: 0.5}
      - {to: [6.6, 4.0], speed_mps: 0.5}
      - {to: [4.0, 6.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: stranger
    wears: both
    start: [7.5, 0.9]
    path:
      - {pause_s: 30}
walls:
  - points: [[2.0, 1.0], [6.0, 1.0]]
