# expect: 4:13 control.mlockall expected true or false
version: 1
control:
  mlockall: maybe
