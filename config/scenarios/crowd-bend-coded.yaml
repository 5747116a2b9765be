# SPDX-License-Identifier: Apache-2.0
# A crowd of four whose beacons each blink a code of their own (the person's: beacon.blink_period_s) walk
# together and bend left: two cut across the person's path on the bend, and one drops back between the robot
# and the person, then turns and walks back past the robot, brushing past the person.
version: 1
name: crowd-bend-coded
description: four wearers, each beacon with a code of its own, walk together and bend left; two cut across the person's path, one drops back and walks back past the robot
duration_s: 32
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: target
    target: true
    wears: both
    start: [1.1, 0.0]
    path:
      - {pause_s: 2}
      - {to: [5.0, 0.0], speed_mps: 0.5}
      - {to: [8.0, 3.0], speed_mps: 0.5}
      - {to: [9.0, 5.5], speed_mps: 0.5}
      - {pause_s: 3}
  - name: left-cutter
    blink_period_s: 0.7
    wears: both
    start: [1.7, 0.7]
    path:
      - {pause_s: 2}
      - {to: [5.4, 0.7], speed_mps: 0.5}
      - {to: [7.4, -1.0], speed_mps: 0.8}
      - {to: [10.0, -2.0], speed_mps: 0.6}
      - {pause_s: 2}
  - name: right-cutter
    blink_period_s: 0.9
    wears: both
    start: [1.8, -0.7]
    path:
      - {pause_s: 2}
      - {to: [5.2, -0.7], speed_mps: 0.5}
      - {to: [6.6, 3.6], speed_mps: 0.9}
      - {to: [6.8, 6.0], speed_mps: 0.6}
      - {pause_s: 2}
  - name: turner
    blink_period_s: 1.2
    wears: both
    start: [1.6, -0.45]
    path:
      - {pause_s: 2}
      - {to: [4.6, -0.45], speed_mps: 0.5}
      - {to: [4.0, 0.3], speed_mps: 0.6}
      - {to: [3.0, 1.0], speed_mps: 0.7}
      - {to: [-2.0, 1.0], speed_mps: 0.8}
      - {pause_s: 2}
