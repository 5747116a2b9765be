# expect: 2:10 version unsupported version
version: 2
