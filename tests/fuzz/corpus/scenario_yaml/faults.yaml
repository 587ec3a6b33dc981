# Every fault on at once (sim/faults.h), at the issue's levels.
faults:
  state: {noise: true, accel_bias_mps2: [0.1, 0, 0], q_bias_rad: 0.001, stuck_channel: LF_KFE, stuck_start_s: 1,
          stuck_ticks: 10, dropout_channel: imu, dropout_start_s: 2, dropout_ticks: 3}
  model: {trunk_mass_scale: 1.1, trunk_inertia_scale: 0.9, com_offset_m: [0.02, 0, 0], arm_payload_kg: 2, leg_mass_scale: 0.9}
  actuator: {delay_ticks: 3, scale_joint: RF_HFE, scale: 0.5, limp_joint: J7, limp_start_s: 1}
  world:
    kicks: [{start_s: 1.0, delta_v_mps: [0, 1.0, 0]}, {start_s: 2.0, delta_v_mps: [0.25, 0, 0], window_s: 0.1}]
    floor_friction: 0.4
  camera: {drop_probability: 0.2, latency_s: 0.1, depth_hole_fraction: 0.1, depth_hole_radius_px: 4}
