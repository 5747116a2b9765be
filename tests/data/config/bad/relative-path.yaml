# expect: 3:12 state_dir expected an absolute path
version: 1
state_dir: var/lib/followd
