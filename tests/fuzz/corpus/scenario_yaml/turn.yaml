# Turn in place by command.yaw_delta_deg (default 180 deg) while trotting.
scenario:
  description: "Turn 180 deg in place while trotting: heading change within 15 deg"
  duration_s: 15.0
  controller: locomotion
command:
  yaw_rate: 0.4           # the turn task's maximum heading rate [rad/s]
  yaw_delta_deg: 180.0
success:
  checks: [tilt, heading, drift]
  max_tilt_deg: 5.0
  max_drift_m: 0.5
