# The robot description of a B1-like electric quadruped (~50 kg) with a Z1-like 6-DoF arm, the same 2F-85-like
# gripper and D435i-like eye-in-hand camera as hyqreal_gen3: what sag's code needs to know of the MJCF beside it
# (robot.xml), by name (docs/robots.md). Frames REP-103; every joint torque-controlled by the `motor` actuator that
# drives it (named after the joint). Numbers: facts.md in this folder (section numbers below).
name: b1_z1
summary: "B1-like electric quadruped (50 kg) with a Z1-like 6-DoF arm (spherical wrist), a 2F-85-like gripper and a
  D435i-like eye-in-hand camera; 55.4 kg in all"
model: robot.xml                 # MJCF, relative to this folder
facts: robots/b1_z1/facts.md     # where its numbers come from (relative to the repository root)

base:
  body: b1_trunk                 # the floating base (REP-103: x forward, y left, z up)
  joint: b1_floating_base        # its free joint
imu:
  site: imu                      # on the trunk, at its origin
  accelerometer: b1_imu_acc      # MJCF sensor names
  gyro: b1_imu_gyro

# In the controller's order: left-front, right-front, left-hind, right-hind. Each leg's joints from the hip:
# abduction/adduction (HAA, + adducts: the axis is -x on the left, +x on the right), hip flexion (HFE, + swings the
# foot backward), knee (KFE, negative, knee rearward) - the conventions of hyqreal_gen3. The foot: a sphere geom and
# a site of that name at its centre.
legs:
  - {name: LF, joints: [FL_hip_joint, FL_thigh_joint, FL_calf_joint], foot: FL_foot}
  - {name: RF, joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint], foot: FR_foot}
  - {name: LH, joints: [RL_hip_joint, RL_thigh_joint, RL_calf_joint], foot: RL_foot}
  - {name: RH, joints: [RR_hip_joint, RR_thigh_joint, RR_calf_joint], foot: RR_foot}

arm:
  base_body: z1_link00           # the arm's mount on the trunk, (0.20, 0, 0.075) in the trunk frame (facts 3)
  joints: [z1_joint1, z1_joint2, z1_joint3, z1_joint4, z1_joint5, z1_joint6]  # base to tool: yaw, pitch, pitch,
                                 #   wrist pitch, wrist yaw, wrist roll (the tool axis)
  wrist_joints: 3                # the last 3 (joints 4-6) form the wrist (eq. 7/8), joints 1-3 the Shelbow (eq. 6):
                                 #   a 3-joint Shelbow has no elbow self-motion (no null space)
  wrist_site: wrist              # WR: where the joint 4, 5, 6 axes meet (spherical wrist, facts 2.3)
  flange_site: flange            # the tool flange, z out of the arm
  tcp_site: tcp                  # the tool centre point, between the pads, 0.120 m beyond the flange
  postures:                      # named postures, base to tool [rad] (facts 2.7)
    home: [0.0, 2.2926, -1.3661, -0.9265, 0.0, 0.0]   # reaching forward: WR 0.45 m ahead of joint 1, 0.17 m above
                                                      #   the arm base, tool horizontal, camera 10 deg down (Search
                                                      #   starts here)
    retract: [0.0, 1.3, -1.0, 0.75, 0.0, 0.0]         # folded up over the trunk's front, tool 60 deg down
    look_down: [0.0, 2.2926, -1.3661, -0.5867, 0.0, 0.0]  # home with the camera 29.4 deg down as the Gen3's look_down
                                                      #   (joint 4 +0.3398 rad: its optical axis pitch, computed
                                                      #   from both MJCFs): the visual-servo scenarios' start

gripper:
  joints: [finger_left_z1, finger_right_z1]  # parallel slides, 0 closed .. 0.0425 open [m]
  actuator: gripper_z1           # the tendon motor: ctrl is the grip force [N], positive opens
  pads: [pad_left_z1, pad_right_z1]  # the finger pads' geoms

camera: wrist_camera             # the eye-in-hand camera (its body rides on the joint-6 link, with the gripper)

# Overrides of config/defaults.yaml for this robot, under the same keys, units and ranges. The defaults are
# HyQReal-Gen3's (140 kg, 0.36/0.38 m legs, 105/52 N m arm); each value here says how it follows from this robot.
# Reference numbers (facts 6, computed in MuJoCo at the standing posture with the arm at home):
#   mass 55.416 kg (HyQReal-Gen3 140 kg, ratio 0.3958); whole-robot rotational inertia about the trunk origin
#   roll/pitch/yaw 1.853/6.655/6.352 (6.027/26.572/26.245, ratios 0.3075/0.2505/0.2420); leg mass 6.295 kg (12.143);
#   arm joint inertias at home 0.775 0.866 0.338 | 0.045 0.045 0.012 (Gen3 0.624 0.955 0.480 0.564 | 0.096 0.116
#   0.053); Cartesian inertia at the wrist point through the Shelbow x/y/z 3.43/3.83/4.22 kg (5.13/7.01/9.21); at
#   the TCP across the tool axis through the wrist y/z 0.83/0.85 kg (1.74/1.41).
# "Keep omega and zeta" below: natural frequency sqrt(k / inertia) and damping ratio d / (2 sqrt(k inertia)) equal
# to HyQReal-Gen3's, so k and d both scale with the inertia ratio.
config:
  robot:
    base_position: [0.0, 0.0, 0.58]  # standing height 0.552 (facts 1.7) + 0.028: dropped onto its feet at start
    leg_joints: [0.0, 0.75, -1.5]    # HFE = theta, KFE = -2 theta with equal 0.35 m links: every foot exactly under
                                     #   its HFE axis, 0.5122 m below the trunk origin (facts 1.7)
    arm_joints: [0.0, 2.2926, -1.3661, -0.9265, 0.0, 0.0]  # the "home" posture above (6 joints)
    gripper_opening_m: 0.0425        # the same 2F-85 stroke: fully open, 42.5 mm per finger (facts 4.1)

  posture:
    # Legs: the trunk's stand mode on joint PD. Vertical stiffness at the feet ~ kp / L^2 and the trunk mass m:
    # keeping omega and zeta needs kp, kd ~ m L^2 = 0.3958 x (0.35 / 0.37)^2 = 0.354 of 400 / 15.
    # (A lab's real B1 uses joint PD 200 / 5, facts S8: the same order.)
    leg_kp: [140.0, 140.0, 140.0]    # [N m/rad]
    leg_kd: [5.3, 5.3, 5.3]          # [N m s/rad]
    # Arm, joint by joint (Z1 joint 1, 2, 3 ~ Gen3 J1, J2, J4; wrist 4-6 ~ J5-J7): keep omega and zeta with the joint
    # inertias at home, kp capped at 2.5 x the torque limit (0.1 rad of error uses at most 25 % of it): joint 1 would
    # need 124 (41 % of 30 N m per 0.1 rad), capped to 75.
    arm_kp: [75.0, 90.0, 60.0, 14.0, 11.5, 7.0]       # [N m/rad]
    arm_kd: [4.8, 4.5, 3.0, 0.47, 0.38, 0.23]         # [N m s/rad] (zeta 0.32 0.26 0.33 0.29 0.27 0.40 as Gen3's)

  locomotion:
    trunk:
      # Linear: keep omega and zeta with the mass: x 0.3958.
      kp_lin: [792.0, 792.0, 2375.0]   # [N/m] (2000, 2000, 6000 x 0.3958)
      kd_lin: [277.0, 277.0, 356.0]    # [N s/m] (700, 700, 900 x 0.3958)
      # Angular: keep omega and zeta with the whole-robot rotational inertia (ratios 0.3075 / 0.2505 / 0.2420). The
      # trunk bodies alone give 0.153 / 0.100 / 0.120 (half these gains): the B1's legs are 45 % of its mass
      # (HyQReal's 35 %), and the wrench acts on the whole robot, so the composite inertia is the physical one.
      kp_ang: [615.0, 751.0, 363.0]    # [N m/rad] (2000, 3000, 1500 x ratios)
      kd_ang: [61.5, 75.0, 60.5]       # [N m s/rad] (200, 300, 250 x ratios)
      f_min_n: 4.0                     # HyQReal's 10 N x 0.3958: the same fraction of the stance load
      # The knee bounds a foot's normal force: at the standing posture a vertical force F needs F x 0.35 sin(0.75)
      # = 0.2386 F on the knee, 140 N m / 0.2386 = 587 N (1.08 m g; HyQReal's 1500 N is 1.09 m g).
      f_max_n: 580.0
    legs:
      # Swing-foot PD scaled with the leg mass (6.295 / 12.143 = 0.518: keep omega and zeta). The Cartesian foot
      # inertias at stance (0.94 / 1.02 / 1.93 kg vs 1.73 / 1.47 / 1.41) would give 1365 / 1735 / 3415 N/m.
      swing_kp: [1300.0, 1300.0, 1300.0]  # [N/m]
      swing_kd: [41.5, 41.5, 41.5]        # [N s/m]
      stance_kd: 1.8                      # [N m s/rad] 5.0 x m L^2 ratio 0.354, as posture.leg_kd
    foothold:
      # Horizontal reach of a foot at the stance height: sqrt(0.70^2 - 0.512^2) = 0.479 m (HyQReal sqrt(0.74^2 -
      # 0.46^2) = 0.58); HyQReal's 0.35 m is 60 % of it -> 0.29 m.
      max_step_m: 0.29
    supervisor:
      min_height_m: 0.28               # HyQReal's 0.25 is 51 % of its 0.492 m stance; 51 % of 0.552 m

  supervisor:
    torque_rate:
      # Arm: libfranka's 1000 N m/s for 105 N m joints scaled by the torque limit (30 / 105): 300 N m/s, full torque
      # in 0.1 s (joint 2's 60 N m in 0.2 s).
      arm_limit_nm_s: 300.0
      # Legs: electric drives (HyQReal's hydraulics were not limited). Reaching 140 N m takes the current loop ~10 ms;
      # a trot's stance torques change by ~100 N m in >= 20 ms (5000 N m/s); 10000 N m/s leaves a factor 2.
      leg_limit_nm_s: 10000.0
    foot_force:
      limit_n: 1600.0                  # HyQReal's 4000 N is 2.9 m g; 2.9 x 55.4 kg x 9.81

  arm:
    # Shelbow (eq. 6) at the wrist point: keep omega and zeta with the Cartesian inertia at the wrist point through
    # the Shelbow joints (x 0.668, y 0.546, z 0.458 of the Gen3's). 0.1 m of error then needs at most 13 N x 0.6 m =
    # 8 N m on 30 N m joints.
    shelbow_kp: [134.0, 27.0, 23.0]    # [N/m] (200, 50, 50 x ratios)
    shelbow_kd: [13.4, 2.7, 2.3]       # [N s/m] (20, 5, 5 x ratios)
    # Stiff Shelbow: the inertia scaling would give 401 / 328 / 275 N/m, but the torque limits bind first: the Gen3's
    # 600 N/m use 34 % of its 105 N m at 0.1 m of error and 0.6 m of lever; 34 % of 30 N m at 0.55 m -> ~190 N/m.
    shelbow_stiff_kp: [200.0, 200.0, 200.0]  # [N/m]
    shelbow_stiff_kd: [19.0, 17.0, 15.5]     # [N s/m] (the Gen3's zeta 0.36 / 0.31 / 0.27 with 200 N/m)
    # Wrist joint impedance (eq. 8), joints 4-6 ~ Gen3 J5-J7: keep omega and zeta of the paper's 100 / 5 with the
    # wrist joint inertias (0.045 0.045 0.012 vs 0.096 0.116 0.053). 0.2 rad of error: 9.4 N m of 30.
    wrist_kpj: [47.0, 38.0, 23.0]      # [N m/rad]
    wrist_kdj: [2.35, 1.9, 1.15]       # [N m s/rad]
    # full_arm_ibvs: eq. 8 on the 6 joints: keep omega and zeta of 100 / (20, 5) joint by joint (joint 1 capped at
    # 75 as posture.arm_kp; the wrist as wrist_kpj).
    full_arm_kpj: [75.0, 90.0, 60.0, 47.0, 38.0, 23.0]   # [N m/rad]
    full_arm_kdj: [19.0, 18.0, 12.0, 2.35, 1.9, 1.15]    # [N m s/rad]
    # The ablation's stiff velocity-controlled arm (arm.mode velocity): the Gen3's 2000 / 60 (J1, J2, J4) and
    # 500 / 15 (J5-J7) loops scaled by the joint inertias at home (ratios 1.242 0.907 0.599 | 0.469 0.388 0.226,
    # zeta kept), then omega halved (kp / 4, kd / 2, zeta still kept): at the inertia ratio alone joint 1's 2484
    # N m/rad saturates its 30 N m at 0.012 rad and winds up (12667 saturated ticks in 4 s of visual-servo, the
    # bottle out of view); at 621 it saturates at 0.048 rad, as the Gen3's J1 does (105 N m / 2000 = 0.053 rad).
    velocity_kpj: [621.0, 454.0, 300.0, 58.5, 48.5, 28.3]  # [N m/rad]
    velocity_kdj: [37.3, 27.2, 18.0, 3.5, 2.9, 1.7]        # [N m s/rad]
    # End-effector impedance (eq. 7) through the wrist: keep omega and zeta with the Cartesian inertia at the TCP
    # across the tool axis, 0.83 / 0.85 kg vs the Gen3's 1.74 / 1.41 kg: ratio 0.54.
    wrist_kpc: [160.0, 160.0, 160.0]   # [N/m]
    wrist_kdc: [5.4, 5.4, 5.4]         # [N s/m]
    wrist_k_roll: 1.15                 # [N m/rad] 5 x the roll-joint inertia ratio 0.0121 / 0.0527 = 0.23
    wrist_d_roll: 0.07                 # [N m s/rad] 0.3 x 0.23

  sag:
    # Grasp: the Gen3 grasped with the object 0.36 m ahead of its joint 1 (0.90 - 0.539); the Z1's joint 1 is at
    # x = 0.20. 0.65 m puts the object 0.45 m ahead of it, the wrist above it 0.48 m from the shoulder (75 % of the
    # 0.644 m reach), and the stool's seat (r 0.17 m) 0.045 m clear of the front hip housings (x 0.3455 + 0.09).
    grasp_distance_m: 0.65
    # Grasp's carry motion: "over 2.5 s J7 peaked at 4.32 rad/s" on the Gen3; the Z1's wrist is limited to pi rad/s,
    # so the Gen3's 4.0-s margin (62 % of its limit) needs 2.5 x 4.32 / (0.62 pi) = 5.5 s.
    place_move_s: 5.5
    # Turning to face an object seen far aside, the Shelbow's wrist point follows at wrist_speed_mps 0.04 m/s, 0.1
    # rad/s on the 0.40 m search circle; the rest of the base's turn is the wrist joints' to take up. The Gen3's
    # J5 and J7 turn without limit; the Z1's joint 4 stops at +-1.518 and joint 5 at +-1.344 rad. At 0.5 rad/s they
    # reached their limits and the bottle left the image (SagApproach at 2.5 m, 120 deg: lost at 14.2 s, the
    # Approach failed; the placement behind, d25_b180, not grasped in 120 s). At 0.2 rad/s every one of
    # test_scenario_sag's runs keeps it. (A faster wrist point, 0.2 m/s, kept it too but, near the bottle after a
    # missed grasp, swung the camera off it: SagGrasp's retry lost it.)
    turn_rate_radps: 0.2
    search:
      # The circle about joint 1 at 0.40 m, 0.25 m high in the horizontal frame (0.0715 m above the shoulder at
      # z = 0.1785): 0.406 m from the shoulder, 63 % of the 0.644 m wrist reach (the Gen3's circle: 60 %); about the
      # home wrist (0.45 m, 0.245 m). limit_deg 120 stays inside joint 1's +-150 deg.
      wrist_radius_m: 0.40
      wrist_height_m: 0.25

  command:
    height_m: 0.55                   # the standing height of leg_joints, 0.552 m (facts 1.7)

  navigation:
    # Half the diagonal of the B1's 1.126 x 0.467 m standing outline (0.61 m) plus the swing, as HyQReal's 0.80 m
    # is its 0.75 m half-diagonal + 0.05.
    footprint_radius_m: 0.65
    self_half_m: [0.75, 0.45]        # half the outline (0.563, 0.234) + HyQReal's margins (0.185, 0.2)

  estimation:
    ekf:
      init_accel_bias_sigma: 0.02    # a consumer MEMS IMU (BMI088-class, see sensors.imu)
    contact:
      # Contact from joint torques (the B1 has no foot force sensor; its torques are current-based, ~6 N of foot-force
      # noise from 1.4 N m / 0.24 m): HyQReal's 50 / 25 N are 15 % / 7 % of its 343 N stance load; the same fractions
      # of 136 N are 20 / 10 N, raised to 30 / 15 N (5 / 2.6 x the noise).
      on_n: 30.0
      off_n: 15.0
      force_scale_n: 3.0             # HyQReal's 6 N x the stance-load ratio 0.4, raised as the thresholds

  sensors:
    imu: consumer                    # the B1's IMU is a MEMS part, not HyQReal's fibre-optic KVH 1775 [assumed]
    joints:
      # No joint torque sensors on the B1 or the Z1: torque from motor current [assumed]: ~1 % of the range as noise,
      # a friction-like offset of ~1.5 %.
      leg_torque_noise_nm: 1.4
      leg_torque_offset_sigma_nm: 2.0
      arm_torque_noise_nm: 0.3
      arm_torque_offset_sigma_nm: 0.5

  vision:
    select:
      # A blob cut by the image border is taken at first sight when its uncut side is within this of the bottle's
      # silhouette: a bottle half in view measures 0.91-1.01 of it; the blue crate cut there 1.5-1.65 from the
      # Gen3's camera, but 1.15-1.2 from the Z1's, 0.2 m lower, which sees less of the crate's top. At the default
      # 0.2 the crate is taken for the bottle and lost when it comes into view (SagDistractor: 2 and 4 losses);
      # 0.1 is midway between 1.01 and 1.2 (measured: rejected at 0.1 and 0.15, taken at 0.2).
      partial_extent_tol: 0.1
    max_qd: 2.9                      # the Z1's wrist limit pi rad/s less 8 % (the Gen3's rule: 4.363 - 8 %)

  fall:
    min_base_height_m: 0.28          # as locomotion.supervisor.min_height_m

# Robot-specific defaults.yaml keys not set here (the HyQReal-Gen3 value stays; how to set them is open):
#   locomotion.gait.step_frequency_hz / duty_factor / swing_height_m (the paper's gait; Froude scaling
#     sqrt(0.492 / 0.552) would give 1.23 Hz; 0.10 m is 0.18 x the B1's hip height);
#   locomotion.trunk.wrench_weights, force_regularisation (relative weights; both terms scale as m^2);
#   arm.nullspace_kp / nullspace_kd (no self-motion in a 3-joint Shelbow: presumably unused for this arm);
#   arm.velocity_task_gain; arm.grip_force_n and posture.gripper_force_n (same gripper, but the Z1's 3 kg payload);
#   supervisor.arm_following.limit_deg (Kinova's following-error bound; Unitree's is not published);
#   supervisor.joint_velocity.brake_gain (one gain for 140 N m legs and 30 N m arm joints);
#   sag.walk_stop_m, sag.wrist_pull_back_m, sag.wrist_above_object_m, sag.grasp.* (tuned on the Gen3's reach);
#   sag.arm_move_s (the Z1's Shelbow is faster, pi vs 2.618 rad/s, its wrist slower, pi vs 4.363);
#   estimation.ekf gyro/accel noise and bias walks (set for the tactical IMU's filter tuning);
#   person_push.stiffness / damping / distance_m (a 2000 N/m hand against a 4.4 kg arm);
#   faults.model.arm_payload_kg (its range [0, 4] is the Gen3's payload; the Z1's is >= 3 kg);
#   success.max_wrist_error_mm, success.max_base_height_error_m, success.max_tilt_deg (absolute bounds).

# This robot's take on a scenario, over the scenario's own keys (docs/robots.md, the layers).
scenarios:
  push:
    # The paper's 200 N for 0.2 s on the 140 kg robot, scaled to the mass (55.4 / 140 = 0.396): the same 0.29 m/s of
    # sideways velocity change.
    pushes: [{body: base, force: [0.0, 79.0, 0.0], start_s: 4.0, duration_s: 0.2}]
  stand-push:
    pushes: [{body: base, force: [0.0, 40.0, 0.0], start_s: 2.0, duration_s: 0.2}]  # 100 N x 0.396
  throw:
    # person2 holds the caught bottle out at 0.63 m (hand 0.60 m), not at 0.83 m (hand 0.80 m) as for the Gen3: a
    # grasp from above (sag.grasp.approach_pitch_deg 90) puts the wrist point 0.336 m over the TCP, so at 0.83 m the
    # pre-grasp wrist is 0.63 m above and 0.45 m ahead of the Z1's shoulder (0.73 m high), beyond its 0.644 m
    # reach; eq. 11 then leans the trunk back to its 20 deg bound, and with the tool pointing down joint 4 needs
    # about 1.9 rad of its +-1.518: it stops at the limit, the TCP 5 cm beyond the bottle, the pads close on its
    # edge and it slips out (measured, docs/robots.md). 0.63 m is about sag-bottle's stool height (0.60 m), where
    # the Z1 grasps 50 of 50. The catch and the throw are the scenario's.
    people:
      - name: person1
        body: [{t_s: 0.0, x: 3.0, y: 1.70, yaw_deg: -90.0}]
        hand: [{t_s: 0.0, pos: [0.45, -0.20, 1.05]}]
        holds_object: true
      - name: person2
        body: [{t_s: 0.0, x: 3.0, y: -1.70, yaw_deg: 90.0}]
        hand: [{t_s: 0.0, pos: [0.45, -0.20, 1.05]}, {t_s: 6.0, pos: [0.45, -0.20, 1.05]},
               {t_s: 7.5, pos: [0.45, -0.20, 0.60]}]
