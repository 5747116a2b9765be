# SPDX-License-Identifier: Apache-2.0
# Two robots side by side follow two people who walk abreast, then swap sides as they walk on: their paths
# cross, and so do the robots'.
version: 1
name: fleet-swap
description: two people walking abreast swap sides while their robots follow
duration_s: 34
bars: {rms_m: 0.25, reacquire_s: 1.0}
people:
  - name: alice
    wears: both
    blink_period_s: 0.5
    marker_id: 7
    start: [1.1, -0.8]
    path:
      - {pause_s: 2}
      - {to: [5.0, -0.8], speed_mps: 0.5}
      - {to: [9.0, 0.8], speed_mps: 0.5}
      - {to: [13.0, 0.8], speed_mps: 0.5}
      - {pause_s: 3}
  - name: bob
    wears: both
    blink_period_s: 0.7
    marker_id: 11
    start: [1.1, 0.8]
    path:
      - {pause_s: 3}
      - {to: [5.5, 0.8], speed_mps: 0.5}
      - {to: [9.5, -0.8], speed_mps: 0.5}
      - {to: [13.5, -0.8], speed_mps: 0.5}
      - {pause_s: 3}
robots:
  - {name: alices, start: [0.0, -0.8, 0.0], follows: alice}
  - {name: bobs, start: [0.0, 0.8, 0.0], follows: bob}
