# expect: 2:10 version must be 1
version: 2
faults: []
