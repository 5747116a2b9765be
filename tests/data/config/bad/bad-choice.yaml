# expect: 3:11 detector 'laser' is not one of
version: 1
detector: laser
