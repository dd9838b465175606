eval:
  every: 2
  every: 3
