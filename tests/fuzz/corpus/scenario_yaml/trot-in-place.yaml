# Walking trot with zero velocity command, arm on board (paper, Sec. IV: 1.3 Hz, duty factor 0.6).
scenario:
  description: "Trot in place for 30 s: no fall, drift < 0.3 m, tilt < 5 deg"
  duration_s: 30.0
  controller: locomotion
success:
  checks: [tilt, drift]
  max_tilt_deg: 5.0
  max_drift_m: 0.3
