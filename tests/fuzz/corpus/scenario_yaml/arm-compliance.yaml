# Standing robot, arm in impedance mode (Shelbow eq. 6 holding the wrist point, wrist eq. 8): known forces at
# the wrist point along y and z (HF); the steady displacement gives the rendered stiffness (F / dx).
scenario:
  description: "Arm compliance: +-10 N at the wrist along y and z, stiffness measured against K_p^sh"
  duration_s: 17.0
  controller: locomotion
locomotion:
  gait:
    start_s: -1.0
arm:
  mode: impedance
  wrist_mode: joint
  shelbow_kp: [300.0, 200.0, 200.0]
  shelbow_kd: [30.0, 25.0, 25.0]   # near critical damping of the ~2 kg apparent wrist mass
pushes:
  - {site: wrist, force: [0.0, 10.0, 0.0], start_s: 1.0, duration_s: 3.0}
  - {site: wrist, force: [0.0, -10.0, 0.0], start_s: 5.0, duration_s: 3.0}
  - {site: wrist, force: [0.0, 0.0, 10.0], start_s: 9.0, duration_s: 3.0}
  - {site: wrist, force: [0.0, 0.0, -10.0], start_s: 13.0, duration_s: 3.0}
success:
  checks: [tilt, stiffness]
