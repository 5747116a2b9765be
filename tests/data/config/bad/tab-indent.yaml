# expect: 4:12 - YAML syntax error
version: 1
follower:
	standoff_m: 1.0
