# expect: 5:5 faults kobuki_silence at 11.0 s overlaps kobuki_unplug at 10.0 s
version: 1
faults:
  - {kind: kobuki_unplug, at_s: 10, duration_s: 2}
  - {kind: kobuki_silence, at_s: 11}
