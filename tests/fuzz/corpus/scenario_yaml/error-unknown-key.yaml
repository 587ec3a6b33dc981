scenario:
  duration_s: 2
  nosuch: 1
