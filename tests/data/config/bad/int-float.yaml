# expect: 4:14 tracker.particles expected an integer
version: 1
tracker:
  particles: 10.5
