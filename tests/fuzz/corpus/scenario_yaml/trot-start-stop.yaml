# Transitions: stand, start trotting in place, walk, stop walking, stop the gait, stand again.
scenario:
  description: "Stand -> trot in place -> walk 0.3 m/s -> trot in place -> stand, without torque jumps"
  duration_s: 12.0
  controller: locomotion
locomotion:
  gait:
    start_s: 1.0
    stop_s: 9.0
command:
  start_s: 3.0
  vx: 0.3
robot:
  base_position: [-3.0, 0.0, 0.50]
success:
  checks: [tilt]
