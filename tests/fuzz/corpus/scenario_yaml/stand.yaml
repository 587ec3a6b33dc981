# The robot stands on its four feet, arm in its home pose: the trunk controller (wrench PD + QP) holds the base.
scenario:
  description: "Stand: hold the base with the trunk controller (height within 2 cm, no MuJoCo warning)"
  duration_s: 5.0
  controller: locomotion
locomotion:
  gait:
    start_s: -1.0   # no gait: four feet in stance
success:
  checks: [height, tilt]
  max_base_height_error_m: 0.02
  max_tilt_deg: 1.0
