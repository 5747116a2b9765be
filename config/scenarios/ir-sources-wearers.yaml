# SPDX-License-Identifier: Apache-2.0
# Wearers of the same beacon among IR sources that are not beacons: the person and one other walk a bend
# side by side, a third crosses their path; five small sources (indicator LEDs, a reflector) stand near the
# path and two lamps shine into the IR cameras.
version: 1
name: ir-sources-wearers
description: three wearers of the same beacon among five IR sources that are not beacons and two lamps
duration_s: 30
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [4.0, 0.0], speed_mps: 0.5}
      - {to: [7.0, 1.5], speed_mps: 0.5}
      - {to: [9.0, 1.0], speed_mps: 0.5}
      - {pause_s: 3}
  - name: beside
    wears: both
    start: [1.3, -0.8]
    path:
      - {pause_s: 2}
      - {to: [4.2, -0.8], speed_mps: 0.5}
      - {to: [7.4, 0.6], speed_mps: 0.5}
      - {to: [10.0, -1.5], speed_mps: 0.5}
      - {pause_s: 2}
  - name: crossing
    wears: both
    start: [6.0, 4.0]
    path:
      - {pause_s: 5}
      - {to: [6.0, -3.0], speed_mps: 0.8}
distractors:
  - {at: [1.6, -0.5]}
  - {at: [3.0, 0.7]}
  - {at: [5.0, -0.9]}
  - {at: [6.5, 2.4]}
  - {at: [8.5, 0.2]}
lamps:
  - {at: [5.5, -1.2], height_m: 1.6}
  - {at: [10.0, 2.0], height_m: 2.4}
