scenario:
  duration_s: [1, 2
