pushes:
  - {body: trunk, force: [0, 100, 0], start_s: .nan, duration_s: 0.2}
