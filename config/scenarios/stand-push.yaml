# Standing robot pushed sideways on the trunk: the posture controller must hold without falling.
scenario:
  description: "Stand and take a 100 N, 0.2 s lateral push at t = 2 s"
  duration_s: 5.0
success:
  max_base_height_error_m: 0.05
  max_tilt_deg: 10.0
pushes:
  - {body: trunk, force: [0.0, 100.0, 0.0], start_s: 2.0, duration_s: 0.2}
