# SPDX-License-Identifier: Apache-2.0
version: 1
name: ir-sources
description: five IR sources that are not beacons (indicator LEDs, a reflector) stand near the path and two lamps shine into the IR cameras while the person walks a bend
duration_s: 30
target: both
person:
  start: [1.1, 0.0]
  path:
    - {pause_s: 2}
    - {to: [4.0, 0.0], speed_mps: 0.5}
    - {to: [7.0, 1.5], speed_mps: 0.5}
    - {to: [9.0, 1.0], speed_mps: 0.5}
    - {pause_s: 3}
distractors:
  - {at: [1.6, -0.5]}
  - {at: [3.0, 0.7]}
  - {at: [5.0, -0.9]}
  - {at: [6.5, 2.4]}
  - {at: [8.5, 0.2]}
lamps:
  - {at: [5.5, -1.2], height_m: 1.6}
  - {at: [10.0, 2.0], height_m: 2.4}
