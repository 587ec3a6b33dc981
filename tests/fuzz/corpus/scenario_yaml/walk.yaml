# Walking trot forward at command.vx (default 0.3 m/s) for 20 s.
scenario:
  description: "Walk forward at 0.3 m/s: mean speed within 15% of the command"
  duration_s: 20.0
  controller: locomotion
command:
  vx: 0.3
success:
  checks: [tilt, speed]
  max_tilt_deg: 5.0
robot:
  base_position: [-4.0, 0.0, 0.50]   # 6 m of free floor ahead
objects:
  stool_position: [-3.0, 4.0]        # out of the way
  bottle_position: [-3.0, 4.0, 0.60]
