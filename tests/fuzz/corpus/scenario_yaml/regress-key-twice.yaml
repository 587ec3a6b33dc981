scenario:
  seed: 1
scenario.seed: 2
