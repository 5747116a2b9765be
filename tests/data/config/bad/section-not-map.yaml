# expect: 3:11 follower expected a mapping of keys
version: 1
follower: 3
