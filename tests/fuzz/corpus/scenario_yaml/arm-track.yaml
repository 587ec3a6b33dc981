# Trotting in place; the Shelbow (eq. 6) holds the wrist point in the horizontal frame while the wrist (eq. 7)
# makes the end-effector circle around it (5 cm radius, 4 s period).
scenario:
  description: "Arm tracking while trotting: wrist held in the HF, end-effector on a circle"
  duration_s: 12.0
  controller: locomotion
arm:
  mode: impedance
  wrist_mode: cartesian
  task: circle
  shelbow_kp: [400.0, 400.0, 400.0]
  shelbow_kd: [40.0, 40.0, 40.0]
success:
  checks: [tilt, drift, wrist]
  max_wrist_error_mm: 30.0
