scenario:
  ? [duration_s, seed]
  : 1
