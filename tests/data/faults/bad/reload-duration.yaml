# expect: 4:41 faults[0].duration_s a reload is an instant: no duration
version: 1
faults:
  - {kind: sighup, at_s: 1, duration_s: 2}
