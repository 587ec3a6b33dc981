robot:
  base_position: [0, 0]
