# The robot stands still on its four feet, arm in its home pose, for 5 s.
# Foundation controller: joint-space posture PD + floating-base gravity compensation.
scenario:
  description: "Stand: hold the home posture for 5 s (base height within 2 cm, no MuJoCo warning)"
  duration_s: 5.0
  controller: posture
