# The foundation's stand controller: joint-space posture PD + floating-base gravity compensation (no QP).
scenario:
  description: "Stand with the joint posture controller (the foundation's, kept as a reference)"
  duration_s: 5.0
  controller: posture
success:
  checks: [height, tilt]
