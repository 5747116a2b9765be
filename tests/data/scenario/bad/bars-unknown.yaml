# expect: 4:8 bars.rms unknown key
version: 1
person: {start: [1, 0], path: []}
bars: {rms: 0.2}
