# Paper Sec. IV-A: trotting in place in front of the bottle, the wrist keeps it centred (IBVS, eq. 8-10).
scenario:
  description: "Visual servoing while trotting in place: the bottle stays in view, |e| < 0.15"
  duration_s: 12.0
  controller: locomotion
locomotion:
  gait:
    start_s: 2.0          # the bottle is centred first, standing
robot:
  arm_joints: [0.0, 0.2618, 3.1416, -2.2689, 0.0, 0.62, 1.5708]
objects:
  stool_position: [2.0, -0.30]
  bottle_position: [2.0, -0.30, 0.60]
arm:
  mode: impedance
  wrist_mode: joint
  shelbow_kd: [20.0, 15.0, 15.0]
vision:
  enabled: true
  start_s: 0.5
  metrics_start_s: 2.0    # statistics over the trot
success:
  checks: [tilt, in_view]
