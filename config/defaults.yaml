# sag scenario defaults: every key a scenario may set, with its unit and frame.
# A scenario file (config/scenarios/*.yaml) overrides some of them; `sag run --set key=value` overrides any.
# A key that is not listed here is an error.
# Every number has a stated range; a value outside it (or NaN, .nan, .inf) is an error naming the key, the file
# and line (or the --set argument) and the range. Unless a key's comment says otherwise: gains (kp, kd, ...)
# [0, 1e6]; times in the run (*start_s) [0, 86400] s; durations (*_s) (0, 86400] s (1 day); positions
# [-100, 100] m; joint positions [-6.3, 6.3] rad; headings and azimuths [-360, 360] deg; forces [0, 1e5] N.
# "(0, 10]" excludes 0 and includes 10; "1..100" is an integer range.
scenario:
  description: ""
  scene: models/scene_arena.xml   # MJCF world, relative to the repository root or absolute
  duration_s: 5.0                 # simulated time [s], (0, 86400]
  seed: 0                         # seeds every random draw of the run, 0..2147483647
  controller: posture             # posture: joint PD + floating-base gravity compensation (foundation)
                                  # locomotion: trunk controller (QP) + leg controller + trot gait

robot:
  name: hyqreal_gen3               # the robot: a folder of robots/ (its robot.yaml and MJCF; docs/robots.md); its
                                   #   robot.yaml's config overrides these defaults, the scenario overrides both
  base_position: [0.0, 0.0, 0.50]  # initial trunk origin, world [m]
  base_yaw_deg: 0.0                # initial heading [deg]
  leg_joints: [0.0, 0.9, -1.8]     # HAA, HFE, KFE of every leg [rad] (HyQReal "home", facts 1.7)
  arm_joints: [0.0, 0.2618, 3.1416, -2.2689, 0.0, 0.9599, 1.5708]  # J1..J7 [rad] (Gen3 "home", facts 2.7): one
                                   #   number per joint of the robot's arm, base to tool
  arm_posture: ""                  # "": robot.arm_joints; else a named posture of the robot (robot.yaml
                                   #   arm.postures: home, retract, look_down) replaces them
  gripper_opening_m: 0.0425        # per finger, 0 closed .. 0.0425 open [m], [0, 0.0425]

objects:
  stool_position: [1.6, 0.3]        # stool centre on the floor, world [m]
  bottle_position: [1.6, 0.3, 0.60] # bottle centre, world [m] (0.50 m seat + 0.10 m half height)
  stool2_position: [5.0, -5.0]      # a second stool, world [m] (parked in a corner unless a scenario uses it)
  distractor_enabled: false         # true: a blue crate (0.25 m cube, the bottle's colour) stands at
                                    #   distractor_position; false: it waits outside the room behind the back
                                    #   wall at [-6.6, 0, 0.125], where the camera can never see it (the position
                                    #   key is then ignored)
  distractor_position: [-6.6, 0.0, 0.125]  # the crate's centre, world [m] (0.125: standing on the floor)
  moves: []                         # the bottle carried by an invisible mocap hand welded to it (physics, not
                                    # teleporting): [{start_s: 12, duration_s: 3, to: [x, y, z], lift_m: 0.15}]
                                    # (lift_m [0, 10])
  target: bottle                    # what the robot grasps in a generated room (scene.generate): bottle, can or
                                    #   box (the arena's own target is the bottle)
  target_size_m: [0.066, 0.066, 0.20]  # bottle, can: diameter, diameter, height; box: x, y, z [m], each
                                    #   [0.03, 0.30] (a 330 ml can: [0.066, 0.066, 0.115])
  target_rgba: [0.05, 0.20, 0.85, 1.0]  # its colour, each [0, 1] (the colour detector's band is vision.hsv_*)
  target_mass_kg: 0.40              # [kg], [0.05, 1.5]

scene:                              # a generated room (docs/rooms.md): drawn from the run's seed at set-up
  generate: false                   # true: the room replaces the arena's stool and bottle, with obstacles,
                                    #   clutter, a distractor and light as its category says
  category: any                     # any (from the seed), open, obstacle, clutter, lying, distractor or light
  distance_m: [1.5, 3.5]            # the target from the robot's start, horizontal [m], each [1, 5] (obstacle:
                                    #   from 3 m, so that one fits between)
  start_clearance_m: 1.0            # nothing stands within this of the robot's start [m], [0.8, 3]

posture:                          # stand controller gains (per joint group)
  leg_kp: [400.0, 400.0, 400.0]   # HAA, HFE, KFE [N m/rad]
  leg_kd: [15.0, 15.0, 15.0]      # [N m s/rad]
  arm_kp: [100.0, 100.0, 100.0, 100.0, 30.0, 30.0, 30.0]  # J1..J7 [N m/rad]
  arm_kd: [5.0, 5.0, 5.0, 5.0, 1.0, 1.0, 1.0]             # [N m s/rad]
  gripper_force_n: 20.0           # tendon force holding the gripper open [N], [-235, 235] (positive opens)

locomotion:
  gait:
    step_frequency_hz: 1.3        # walking trot (paper, Sec. IV) [Hz], (0, 10]
    duty_factor: 0.6              # (0.5, 1): a walking trot
    swing_height_m: 0.10          # [m], (0, 0.5]
    start_s: 0.5                  # the trot starts here (-1: never, the robot stands) [s], [-1, 86400]
    stop_s: -1.0                  # and stops here (-1: never) [s], [-1, 86400]
  trunk:                          # eq. 3-4 gains (x, y, z / roll, pitch, yaw, horizontal-frame axes)
    kp_lin: [2000.0, 2000.0, 6000.0]  # [N/m]
    kd_lin: [700.0, 700.0, 900.0]     # [N s/m]
    kp_ang: [2000.0, 3000.0, 1500.0]  # [N m/rad]
    kd_ang: [200.0, 300.0, 250.0]     # [N m s/rad]
    mu: 0.6                       # friction coefficient assumed by the QP (floor: 0.8), (0, 2]
    f_min_n: 10.0                 # normal force bounds of a stance foot [N]
    f_max_n: 1500.0               #   (0, 1e5], > f_min_n
    wrench_weights: [1.0, 1.0, 1.0, 20.0, 20.0, 20.0]  # Q of eq. 2 (force, moment), each [0, 1e6]
    force_regularisation: 0.005   # R of eq. 2 (penalises internal forces; smaller lets the optimum jump), (0, 1000]
  legs:
    swing_kp: [2500.0, 2500.0, 2500.0]  # swing-foot Cartesian PD [N/m]
    swing_kd: [80.0, 80.0, 80.0]        # [N s/m]
    stance_kd: 5.0                # stance joint damping [N m s/rad]
  foothold:
    capture_gain: 1.0             # capture-point feedback gain, [0, 10]
    max_step_m: 0.35              # [m], (0, 2]
  supervisor:
    max_tilt_deg: 40.0            # roll or pitch beyond this: fall, damping mode [deg], (0, 90]
    min_height_m: 0.25            # trunk origin above the ground [m], [0, 2]

supervisor:                       # the robot-level monitors in the 1 kHz tick (control/supervisor.h), each counted in
                                  # summary.json's supervisor.monitors (ticks, episodes, first_s, worst) and an event;
                                  # fail: true makes a violation fail the run (its check monitor_<name>)
  joint_position:                 # q beyond the model's joint range (MuJoCo's limits are soft)
    enabled: true
    fail: false
    margin_rad: 0.02              # tolerated penetration [rad], [0, 1]
  joint_velocity:                 # |qd| beyond the model's user velocity limit (facts 1.6, 2.6), enforced by a brake
    enabled: true
    fail: false
    margin_rad_s: 0.0             # [rad/s], [0, 100]
    brake_gain: 5.0               # brake torque per rad/s of excess speed [N m s/rad], [0, 1e4]
  torque_rate:                    # |d tau/dt| of a joint torque command
    enabled: true
    fail: false
    arm_limit_nm_s: 1000.0        # arm joints (libfranka's kMaxTorqueRate) [N m/s], (0, 1e7]
    leg_limit_nm_s: 0.0           # legs (hydraulic: not limited by default; 0 = not monitored) [N m/s], [0, 1e7]
    enforce: true                 # rate-limit the command as libfranka's limitRate does by default (the limited
                                  # ticks are counted as acted_ticks); false: a faster command is a violation
  foot_force:                     # a foot's contact force (its load cell)
    enabled: true
    fail: false
    limit_n: 4000.0               # [N], (0, 1e6]
  arm_following:                  # joint-space arm reference vs the joints (Kinova's following-error bound); past it
    enabled: true                 # the arm holds the last reference within it, at rest, the IBVS paused there
    fail: false
    limit_deg: 5.0                # [deg], (0, 180]
    min_hold_s: 0.2               # the shortest hold; then follow again once within half the bound [s], [0, 10]
  qp_infeasible:                  # ticks where the trunk QP was infeasible (or its data invalid)
    enabled: true
    fail: false
  qp_iterations:                  # ticks where the trunk QP hit its iteration cap
    enabled: true
    fail: false

arm:                              # the arm controller (paper, Sec. II-D), horizontal-frame (HF) references
  mode: hold                      # hold: joint PD + gravity compensation (posture.arm_* gains)
  hold_posture: initial           # what hold mode holds: initial (robot.arm_joints), home or retract (facts 2.7)
                                  # impedance: Shelbow eq. 6 + wrist eq. 7 or 8; velocity: stiff baseline arm
                                  #   (with vision: IBVS through all seven joints, stiff joint loops);
                                  # full_arm_ibvs: IBVS through all seven joints, each in joint impedance
                                  #   (arm.full_arm_kpj/kdj); otherwise as impedance (docs/results.md, campaigns)
  wrist_mode: joint               # joint: eq. 8 joint impedance; cartesian: eq. 7 end-effector impedance
  shelbow_kp: [200.0, 50.0, 50.0] # K_p^sh, HF x y z [N/m] (paper: 50 on y and z)
  shelbow_kd: [20.0, 5.0, 5.0]    # K_d^sh [N s/m] (paper: 5 on y and z)
  shelbow_stiff_kp: [600.0, 600.0, 600.0]  # the SAG tree's open-loop motions (Search paths, Grasp) [N/m]
  shelbow_stiff_kd: [40.0, 40.0, 40.0]     # [N s/m]
  nullspace_kp: 5.0               # elbow self-motion posture term [N m/rad]
  nullspace_kd: 1.0               # [N m s/rad]
  wrist_kpj: [100.0, 100.0, 100.0]  # K_pj^wr [N m/rad] (paper: 100)
  wrist_kdj: [5.0, 5.0, 5.0]        # K_dj^wr [N m s/rad] (paper: 5)
  full_arm_kpj: [100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0]  # full_arm_ibvs: eq. 8 on J1-J7 [N m/rad]
  full_arm_kdj: [20.0, 20.0, 20.0, 20.0, 5.0, 5.0, 5.0]           #   [N m s/rad] (J1-J4: 20, docs/deviations.md)
  wrist_kpc: [300.0, 300.0, 300.0]  # K_pc^wr, end-effector [N/m]
  wrist_kdc: [10.0, 10.0, 10.0]     # K_dc^wr [N s/m]
  wrist_k_roll: 5.0               # camera roll about the tool axis [N m/rad]
  wrist_d_roll: 0.3               # [N m s/rad]
  velocity_task_gain: 5.0         # baseline: task-space gain [1/s], (0, 100]
  velocity_kpj: [2000.0, 2000.0, 2000.0, 2000.0, 500.0, 500.0, 500.0]  # baseline: its stiff joint loops [N m/rad]
  velocity_kdj: [60.0, 60.0, 60.0, 60.0, 15.0, 15.0, 15.0]             #   [N m s/rad]
  gripper: open                   # open | close
  grip_force_n: 100.0             # closing force [N] (2F-85: 20-235 N), (0, 235]
  task: hold                      # hold: home wrist/end-effector; circle: the end-effector circles the wrist
  circle_radius_m: 0.05           # [m], (0, 1]
  circle_period_s: 4.0            # [s]
  wrist_offset_hf: [0.0, 0.0, 0.0]  # added to the home wrist position [m], each [-1, 1]

behaviour:                        # what decides the references (the Behaviour stage)
  kind: script                    # script: the time script of the locomotion.gait, command, arm.task and
                                  #   vision keys; tree: the behaviour tree of behaviour.tree (SAG)
  tree: config/trees/sag.xml      # BT.CPP v4 (or v3) XML, relative to the repository root or absolute
  main_tree: ""                   # the <BehaviorTree ID> to run ("": the file's main_tree_to_execute), e.g.
                                  #   Search, FindAndApproach or Grasp to run one phase of sag.xml
  tick_rate_hz: 100.0             # tree ticks per simulated second [Hz], (0, 1000]

sag:                              # the SAG nodes' tuning (paper, Sec. III); the tree XML holds the order
  confirm_frames: 3               # a detection is confirmed after this many frames in a row, 1..100
  attempts: 8                     # Search-Approach-Grasp attempts (a loss or a missed grasp uses one), 1..100
  lost_after_s: 1.0               # not seen for this long during Approach/Grasp: lost [s], (0, 86400]
  stop_depth_m: 0.7               # Approach ends at this camera depth (paper: 0.7 m) [m], (0, 10]
  arm_move_s: 2.5                 # duration of a point-to-point arm motion (min-jerk) [s], (0, 86400]
  place_move_s: 4.0               # Grasp: the arm from the servo's pose to the carry pose (tool down) while the base
                                  #   places the object; over 2.5 s J7 peaked at 4.32 rad/s, 99% of its limit,
                                  #   on sag-bottle with the model mismatches [s], (0, 86400]
  turn_rate_radps: 0.5            # base yaw rate bound while turning [rad/s], (0, 10]
  heading_gain: 1.5               # yaw rate per rad of heading error [1/s], (0, 100]
  aligned_deg: 7.0                # Approach: the base faces the object below this heading error [deg], (0, 180]
  approach_speed_mps: 0.3         # Approach: forward speed bound [m/s], (0, 5]
  back_off_speed_mps: 0.1         # Approach, when its walk begins nearer than stop_depth_m (an object found beside
                                  #   the robot): backward speed bound [m/s], (0, 5]
  wrist_speed_mps: 0.04           # the Shelbow reference's speed while the wrist servoes [m/s], (0, 5]
  approach_gain: 0.6              # forward speed per metre still to go [1/s], (0, 100]
  walk_stop_m: 1.5                # Grasp: the servoed walk ends with the object this far ahead (HF) [m], (0, 100]
  grasp_distance_m: 0.90          # Grasp: the base then places the object this far ahead, centred [m], (0, 2]
  grasp_speed_mps: 0.15           # Grasp: walking speed bound [m/s], (0, 5]
  wrist_pull_back_m: 0.15         # Grasp: the wrist's longitudinal distance reduced by this [m], [0, 2]
  wrist_above_object_m: 0.15      # Grasp: the wrist this far above the object's height (paper: 0; at 0 the
                                  #   forearm points down so steeply that J6 runs into its limit) [m], [-2, 2]
  estimate_s: 1.0                 # Grasp: the object's 3-D position averaged over this [s], (0, 86400]
  place_timeout_s: 20.0           # Grasp: the base placement fails after this [s], (0, 86400]
  settle_s: 1.5                   # Grasp: after the trot stops, before the open-loop motion [s], [0, 86400]
  lean_s: 1.0                     # Grasp: time for the pitch of eq. 11 [s], [0, 86400]
  descend_s: 1.5                  # Grasp: pre-grasp to grasp [s], (0, 86400]
  close_s: 1.0                    # Grasp: gripper closing time [s], (0, 86400]
  path:                           # Approach, beyond the paper: the walk round obstacles (FollowPath, issue 27)
    lookahead_m: 0.6              # the base heads for the path's point this far on [m], (0, 5]
    max_vy_mps: 0.2               # lateral speed bound on the path (the velocity scaled down) [m/s], (0, 5]
    view_offset_deg: 45.0         # the heading turns towards the object, at most this far from the walk's
                                  #   direction; the wrist's servo turns the camera the rest [deg], [0, 180]
  search:                         # Sec. III-A, horizontal frame
    wrist_radius_m: 0.40          # wrist circle about the arm base (J1 axis) [m], (0, 2]
    wrist_height_m: 0.40          # its height [m], [-2, 2]
    limit_deg: 120.0              # A and B: this far left and right of forward [deg], (0, 180]
    wrist_rate_radps: 0.4         # angular speed of the wrist on the circle [rad/s], (0, 10]
    ee_pitch_deg: 11.5            # tool axis below the horizontal during the search [deg], [-90, 90]
    ee_scan_end_deg: 180.0        # the backward scan turns the tool up to this yaw [deg], (0, 360]
    ee_scan_rate_radps: 0.5       # its yaw rate [rad/s], (0, 10]
  grasp:                          # Sec. III-C
    approach_pitch_deg: 90.0      # tool axis below the horizontal at the grasp (90: from above) [deg], [-90, 90]
    grasp_height_m: 0.07          # TCP above the object centre at the grasp [m], [-1, 1]
    pregrasp_back_m: 0.10         # pre-grasp: backed off along the tool axis [m], [0, 1]
    lift_m: 0.15                  # lift height [m], (0, 2]
    object_width_m: 0.066         # gripped: the gripper stopped on an object while closing, its opening within
    width_tol_m: 0.015            #   object_width_m +- width_tol_m [m], each (0, 0.085] (the 66 mm bottle reads
                                  #   57 mm: the pads press into the soft contact); a generated room sets the width
                                  #   from objects.target_size_m
    lying: true                   # a target seen lying on its side, its axis known (vision.detector=depth), is
                                  #   grasped from above across its axis; false (or the colour detector): it ends
                                  #   the run (ObjectUpright)
    lying_grasp_height_m: 0.005   # the TCP above a lying target's centre [m], [-1, 1]

command:                          # base commands, horizontal frame, rate-limited
  start_s: 1.5                    # velocity commands apply from here [s]
  vx: 0.0                         # forward [m/s], [-5, 5]
  vy: 0.0                         # lateral [m/s], [-5, 5]
  yaw_rate: 0.0                   # [rad/s], [-10, 10]
  yaw_delta_deg: 0.0              # turn task: change the heading by this much (0: off) [deg], [-3600, 3600]
  height_m: 0.49                  # trunk origin above the ground [m], (0, 2]
  pitch_deg: 0.0                  # base pitch [deg], positive nose down, [-90, 90]

navigation:                       # the robot's obstacle map and path round obstacles (docs/rooms.md, issue 27)
  enabled: true                   # false: the Approach walks straight at the object, as the paper's
  standoff_m: 1.8                 # the path ends at a free place this near the object, the rest is the paper's
                                  #   straight walk [m], (0, 10]
  footprint_radius_m: 0.80        # a circle that holds the trunk and the legs (1.33 x 0.70 m and the swing) [m],
                                  #   (0, 5]
  margin_m: 0.10                  # kept from obstacles beyond the footprint [m], [0, 5]
  escape_m: 1.0                   # a start inside a margin may leave it along this much of the path [m], [0, 10]
  replan_period_s: 0.5            # the path is replanned this often (and when the object moved) [s], (0, 86400]
  frame_every: 3                  # every n-th camera frame feeds the map (10 Hz at 30 fps), 1..1000
  pixel_stride: 8                 # every n-th pixel of its depth, both ways [px], 1..64
  self_half_m: [0.85, 0.55]       # the robot's own trunk and legs: points above this box about the trunk (its x,
                                  #   y half-extents) are not obstacles [m], [0, 5]
  map:                            # a 2-D grid in the odometry frame (robot/navigation/obstacle_map.h)
    cell_m: 0.05                  # [m], (0, 1]
    half_size_m: 6.0              # it spans this far about the odometry origin [m], (0, 50]
    floor_m: 0.05                 # points higher than this above the floor are obstacles ... [m], [0, 5]
    max_height_m: 1.0             # ... up to this (above: nothing the trunk or the legs hit) [m], (0, 5]
    clear_below_m: 0.25           # a ray lower than this over a cell sees it free [m], [0, 5]
    max_range_m: 4.0              # points farther from the camera are not used [m], (0, 100]

estimation:                       # what the robot's computer infers from its own sensors
  source: ekf                     # the base state: ekf (its own estimator) or truth (the simulator's, for comparison)
  ekf:                            # error-state EKF: IMU prediction, leg-odometry update (robot/estimation/base_estimator.h)
    gyro_noise: 0.001             # gyro white noise density [rad/s/sqrt(Hz)], (0, 1]
    accel_noise: 0.02             # accelerometer white noise density [m/s^2/sqrt(Hz)], (0, 10]
    gyro_bias_walk: 0.00001       # gyro bias random walk [rad/s^2/sqrt(Hz)], (0, 1]
    accel_bias_walk: 0.0001       # accelerometer bias random walk [m/s^3/sqrt(Hz)], (0, 10]
    leg_velocity_sigma: 0.125     # one stance foot's base-velocity measurement, per axis [m/s], (0, 10]: 0.05 of
                                  #   noise, x 2.5 because the drive's 50 Hz filter correlates it over 2 tau = 6.4
                                  #   ticks (at 0.05 the stiff velocity arm went unstable on the EKF)
    slip_gate: 16.27              # chi-square (3 dof, 0.1%) beyond which a stance foot is taken as slipping, (0, 1e6]
    slip_sigma: 0.05              # ... measured against this noise of a still foot's velocity, per axis [m/s], (0, 10]
    position_walk: 0.01           # process noise on the position [m/sqrt(s)], (0, 10] (the legs' errors are not
                                  #   white: it keeps the height anchors below their weight)
    flat_ground: true             # the feet stand on one flat floor: each stance foot anchors the height at the
                                  #   floor's (false: at its touchdown height; the height then ratchets ~1 mm/s)
    anchor_delay_ticks: 30        # a stance foot anchors the height this long after its touchdown [ticks], 0..1000
    velocity_delay_ticks: 40      # a stance foot measures the base velocity this long after its touchdown [ticks],
                                  #   0..1000: a foot lands moving and slides ~3.8 mm in its first 30-45 ms (trot-
                                  #   in-place, MuJoCo's contact); taken as still, the odometry drifted 2.5 mm/s
    init_gyro_bias_sigma: 1.0e-5  # the gyro bias at the start [rad/s], (0, 1] (KVH 1775: 2.4e-7; BMI088: 9.7e-6)
    init_accel_bias_sigma: 0.01   # the accelerometer bias at the start [m/s^2], (0, 10] (KVH: 4.9e-4; BMI088: 0.02)
    foot_height_sigma: 0.005      # a stance foot's height above its touchdown anchor, per tick [m], (0, 1]
  contact:                        # foot contact from the joint torques (HyQReal has no foot sensor)
    on_n: 50.0                    # contact from this estimated normal force [N], (0, 10000]
    off_n: 25.0                   # until it drops below this [N], (0, 10000], <= on_n
    force_scale_n: 6.0            # the force's logistic likelihood: a prior p moves both thresholds by
                                  #   force_scale_n ln(p / (1 - p)) [N], (0, 1000] (estimation/contact_prior.h)
    prior:                        # the gait's schedule as P(contact) (Bledt et al. 2018); 0.5 everywhere: none
      stance: 0.9                 # in the scheduled stance and standing, (0, 1): thresholds 13 N lower
      swing: 0.1                  # in mid-swing, (0, 1): 13 N higher
      transition_s: 0.03          # even odds at the scheduled liftoff and touchdown, within this [s], (0, 1]

sensors:                          # what the robot's sensors read of the simulator's truth (docs/sensors.md)
  imu: tactical                   # the trunk IMU at 1 kHz (sim/imu_model.h): tactical (KVH 1775, HyQReal's: ARW
                                  #   0.012 deg/sqrt(h), bias 0.05 deg/h; VRW 0.12 mg/sqrt(Hz), bias 0.05 mg),
                                  #   consumer (Bosch BMI088: 0.014 deg/s/sqrt(Hz), 2 deg/h; 175 ug/sqrt(Hz), 2 mg)
                                  #   or ideal (the truth)
  joints:                         # encoders and torque sensors of the 19 leg and arm joints (sim/joint_sensors.h)
    enabled: true                 # false: the truth passes through
    encoder_lsb_rad: 4.79e-5      # the encoder's count (17-bit absolute: 2 pi / 2^17) [rad], (0, 0.01]
    velocity_cutoff_hz: 50.0      # the drive's velocity: the counts differenced at 1 kHz, then a first-order
                                  #   low-pass at this cutoff [Hz], [0, 1000] (0: the raw difference)
    leg_torque_noise_nm: 0.5      # HyQReal's load cells: noise RMS [N m], [0, 100] (no data sheet: ~0.2% of the
                                  #   ~300 N m range)
    leg_torque_offset_sigma_nm: 1.0  # ... a calibration offset per run and joint, drawn with this sigma [N m], [0, 100]
    arm_torque_noise_nm: 0.05     # Gen3's joint torque sensors: noise RMS [N m], [0, 10] (no data sheet at hand)
    arm_torque_offset_sigma_nm: 0.2  # ... offset per run [N m], [0, 10]

camera:                           # eye-in-hand RGB-D (D435i-like, colour and depth aligned)
  enabled: true
  width: 640                      # [px], 1..1280
  height: 480                     # [px], 1..720
  render_threads: 1               # threads that render the frames while the physics runs on (the frame is needed
                                  #   only after the latency; the same log with any number), 0 (render on the
                                  #   physics thread)..4
  textures: false                 # false: textured surfaces (the floor's checker) in their mean colour, a third
                                  #   faster on a CPU rasteriser; nothing blue either way (docs/performance.md)
  rate_hz: 30.0                   # frames per simulated second [Hz], (0, 1000]
  latency_s: 0.0333               # capture -> delivery to the vision pipeline [s] (one frame), [0, 10]
  depth_noise_scale: 1.0          # x the D435i RMS law Z^2 * 0.08 / (390 px * 0.05 m); 0: noiseless; [0, 100]
  drop_probability: 0.0           # each frame is lost with this probability, [0, 1]

vision:                           # colour segmentation + IBVS on the wrist (paper, Sec. III-B)
  enabled: false                  # true: the wrist follows the visual servo (eq. 8 references, eq. 10)
  start_s: 0.5                    # visual servoing starts here [s], [0, 86400]
  law: paper                      # paper: xi_c = -lambda L^+ e, qd = J_wr^+ xi_c; joint_space: qd = -lambda (L V J_wr)^+ e
  lambda: 3.0                     # IBVS gain [1/s] (paper: 3.0), (0, 100]
  max_qd: 4.0                     # wrist joint velocity bound of the IBVS's reference [rad/s] (the Gen3's J5-J7
                                  #   limit 4.363 rad/s less 8%; 2.0 before issue 24), (0, 10]
  lost_timeout_s: 0.5             # no detection for this long: the object is lost [s], (0, 86400]
  frame_slack: 0.5                # a camera frame is missing when none came for (k + frame_slack) frame periods
                                  #   (1 / camera.rate_hz) after the last one, k = 1, 2, ... [frame periods], [0, 10]
  hold_frames: 3                  # the last frame's wrist-rate reference is held across this many missing frames
                                  #   (not frames without the object: those stop the wrist at once), 0..1000
  hold_decay_s: 0.1               # then it decays to zero, exp(-t / hold_decay_s) [s], (0, 10]
  compensate_ego_motion: false    # also cancel the image motion caused by base, legs and Shelbow (not in the paper)
  hsv_min: [100, 120, 40]         # colour segmentation thresholds, OpenCV HSV (H 0-180, S, V 0-255), min <= max
  hsv_max: [130, 255, 255]
  occluder_margin_m: 0.2          # a blob whose outline borders a surface this much nearer than it on one side
                                  #   (the robot's own trunk in front) is cut, as at the image border: at first
                                  #   sight not taken for the target; 0: not checked [m], [0, 10]
  detector: color                 # color: the paper's colour segmentation (the HSV box above); depth: the objects
                                  #   segmented from depth (support planes by RANSAC, connected clusters, PCL), each
                                  #   scored by the colour and by its shape from any side (docs/rooms.md)
  depth:                          # vision.detector=depth
    max_range_m: 4.0              # points farther are not segmented [m], (0, 20]
    plane_stride: 4               # RANSAC on every n-th pixel both ways [px], 1..64
    plane_threshold_m: 0.015      # a support plane's inlier distance [m], (0, 1]
    min_plane_extent_m: 0.15      # a support's inliers spread this far both ways (a bottle's top does not) [m], [0, 10]
    cluster_tolerance_m: 0.02     # neighbouring points nearer than this + 3 sqrt(2) x the depth noise are one
                                  #   object [m], (0, 1]
    min_colour_fraction: 0.5      # of an object's pixels in the colour box (value from 10: dim light), [0, 1]
    shape_tol: 0.3                # the silhouette's extents within (1 + this) x the target's, [0, 10]
  metrics_start_s: 0.5            # feature error statistics from here [s], [0, 86400]
  object_radius_m: 0.033          # the target's radius (an upright cylinder: the bottle), for its 3-D position;
                                  #   0: the visible surface's centre is the position [m], [0, 1]
  object_height_m: 0.20           # the height of its colour (the bottle's blue body), for the target selection's
                                  #   extent check (a blob's box against the target's projected silhouette);
                                  #   0: not checked [m], [0, 10]
  target_feedforward: false       # beyond the paper: a Kalman filter on the 3-D detections (constant velocity, or
                                  #   ballistic once the object flies) predicts the target's image motion, fed
                                  #   forward in the IBVS (xi_c = -lambda L^+ e - L^+ de/dt) and bridging lost frames
  target_bridge_s: 0.2            # feedforward on: a frame without the object is replaced by the prediction for
                                  #   up to this long after the last sighting [s], [0, 10]
  target_meas_noise_m: 0.01       # the filter's 3-D measurement noise, 1 sigma [m], (0, 10]
  select:                         # the target among the blobs of its colour (a second blue object in the room)
    size_ratio_max: 2.0           # of the target's size: the blob's smaller box side over the width 2 r f / Z of
                                  #   object_radius_m at its depth lies in [1 / this, this] (at the image
                                  #   border: only <= this), [1, 100]
    gate_m: 0.3                   # and within this of where the target is expected (the filter's prediction,
                                  #   else its last sighting) [m], (0, 100]
    gate_speed_mps: 2.0           #   the gate grows by this per second since the last sighting [m/s], [0, 100]
    memory_s: 3.0                 #   the expected position is forgotten this long after the sighting [s],
                                  #   [0, 86400]
    same_object_m: 0.2            # blobs of the target's size closer than this are parts of one object (the
                                  #   largest is taken); farther apart, the frame is ambiguous: none taken [m],
                                  #   [0, 100]
    partial_extent_tol: 0.2       # a blob cut by the image border along one image axis (the target half in view)
                                  #   is taken at first sight when its box side along the other axis is within
                                  #   this fraction of the target's silhouette there (the full height of a bottle
                                  #   cut at the left or right border); -1: such a blob is never taken at first
                                  #   sight [1], [-1, 10]

video:                            # scene view with the camera inset (needs ffmpeg)
  enabled: true
  fps: 30.0                       # (0, 240]
  render_thread: true             # draw and encode the video on a thread of its own (false: on the physics
                                  #   thread); the video is the same either way
  width: 960                      # [px], 1..1280 (rounded down to even)
  height: 540                     # [px], 1..720
  preset: superfast               # x264: ultrafast, superfast, veryfast, faster, fast, medium (each step slower
                                  #   costs 1.2-1.5x the encoding CPU, gives a file less than half as large)
  distance_m: 3.2                 # external view: distance to the trunk [m], (0, 100]
  azimuth_deg: 135.0
  elevation_deg: -20.0            # [-90, 90]

log:
  rate_hz: 100.0                  # rows of log.csv per simulated second, (0, 1000]

record:
  mcap:                           # run.mcap, for Foxglove (docs/foxglove.md); written on a thread of its own
    enabled: true                 # false, or --no-mcap: no run.mcap
    state_rate_hz: 100.0          # /joint_states, /grf, /features, /base_command, /phase, /supervisor [Hz], (0, 1000]
    tf_rate_hz: 50.0              # /tf: every link, the camera, the estimate, the horizontal frame [Hz], (0, 1000]
    scene_rate_hz: 10.0           # /scene: what moves, and the detected object [Hz], (0, 1000]
    camera_every: 1               # every n-th frame the robot received goes to /camera/* (0: no images), 0..1000
    depth: true                   # /camera/depth: 16-bit PNG in mm
    depth_every: 6                #   with every n-th of those frames (5 Hz: a noisy depth PNG is 10x a JPEG's size and
                                  #   3x its time), 1..1000
    color_format: jpeg            # /camera/color: jpeg or png (png: the frame, pixel for pixel)
    jpeg_quality: 90              # 1..100
    png_level: 1                  # the PNGs' zlib level, 0..9 (0: stored, the chunk's compression does the rest)
    compression: zstd             # the chunks': zstd, lz4 or none
    chunk_kb: 1024                # uncompressed size of a chunk [KiB], 1..65536

success:                          # criteria checked at the end of the run
  checks: [height, tilt]          # any of: height, tilt, drift, speed, heading, recovered, stiffness, wrist,
                                  #         centred, in_view, grasped, behaviour, no_collision (the trunk, legs
                                  #         or arm never touched furniture, an obstacle, a wall or a person)
  min_lift_m: 0.10                # grasped: the object this far above its start, both pads on it, for the last
  hold_s: 2.0                     #   hold_s seconds of the run [m, s]
  pad_contact_n: 1.0              # grasped: a pad touches the object above this normal force (the simulator's
                                  #   truth; the robot knows only its gripper's status) [N], (0, 1000]
  max_drift_m: 0.3                # drift: horizontal distance from the start [m]
  speed_tolerance_rel: 0.15       # speed: |mean forward speed / command.vx - 1|, (0, 10]
  heading_tolerance_deg: 15.0     # heading: |heading change - command.yaw_delta_deg|, (0, 360]
  stiffness_tolerance_rel: 0.15   # stiffness: |measured / arm.shelbow_kp - 1| on every pushed axis, (0, 10]
  max_wrist_error_mm: 20.0        # wrist: largest wrist-point error from its reference, HF [mm], (0, 1e5]
  max_time_to_center_s: 1.5       # centred: |(x, y)| < 0.01 within this time of the visual servo start [s]
  max_recenter_time_s: 1.5        # recentred: after each person's push, |(x, y)| < 0.02 again within this [s]
  max_feature_err: 0.15           # in_view: the object seen in every frame, |(x, y)| below this, (0, 10]
  max_base_height_error_m: 0.02   # |z - z(0.5 s)| over the run after settling [m], (0, 10]
  max_tilt_deg: 5.0               # trunk tilt [deg], (0, 180]
  settle_s: 0.5                   # time allowed to settle after the start [s]

fall:                             # a fall ends the run
  min_base_height_m: 0.25         # [m], [0, 10]
  max_tilt_deg: 60.0              # [deg], (0, 180]

pushes: []                        # [{body: base, force: [0, 200, 0], start_s: 2.0, duration_s: 0.2}] world [N]
                                  #   (body: base is the robot's base, robot.yaml base.body; or a body of the scene),
                                  #   each force component [-1e12, 1e12] (up to forces that break the physics)

# People in the scene (sim/people.h): scripted mocap bodies (the scene has person1 and person2, parked in
# corners). Each: {name: person1, body: [{t_s, x, y, yaw_deg}], hand: [{t_s, pos: [x, y, z]}] (hand in the
# person's frame: x forward, y left, z up from the floor), holds_object: false, catch_radius_m: 0.05,
# release_on_grasp: true, pushes: [{start_s, move: [dx, dy, dz]}]} (yaw_deg [-720, 720], hand pos each [-3, 3] m,
# catch_radius_m (0, 2], move each [-2, 2]). A push: the hand grabs the robot point
# through a spring-damper and moves by `move` (the robot's trunk frame at the grab, as a unit direction scaled by
# person_push.distance_m, or metres when person_push.distance_m is 0).
people: []
person_push:                      # the springs of the people's pushes (issue defaults: 2000 N/m, 50 N s/m)
  site: forearm                   # the robot point the hand grabs (forearm: the link between J4 and J5)
  distance_m: 0.10                # how far the hand moves along each push's direction [m], [0, 2]
  move_s: 1.0                     # the hand moves in [s] (minimum jerk) ...
  hold_s: 1.0                     # ... holds [s], then lets go
  reach_s: 1.0                    # the hand reaches the point before, and returns after [s]
  stiffness: 2000.0               # [N/m], (0, 1e6]
  damping: 50.0                   # [N s/m], [0, 1e5]
throws:                           # the bottle thrown from one person to another along a ballistic arc
  count: 0                        # throws; they alternate between `from` and `to`; 0..100
  start_s: 8.0                    # the first wind-up starts [s]
  interval_s: 4.0                 # between throws [s]
  from: person1
  to: person2
  apex_m: 0.44                    # apex above the release at speed_scale 1: flight sqrt(8 apex / g) = 0.60 s, (0, 10]
  speed_scale: 1.0                # horizontal speed x this (flight time / this, apex / this^2), (0, 10]
  windup_s: 0.25                  # the hand accelerates the bottle from rest to the release speed in [s], (0, 10]
  caught: true                    # false: the catcher misses, the bottle falls

# Fault injection (sim/faults.h): everything off by default, every draw seeded from scenario.seed. The summary's
# "faults" block lists what a run injected ({} when nothing).
faults:
  state:                          # the sensors' readings (sim/sensor_faults.h), after their models: the robot's
                                  #   estimator is what these reach (with estimation.source truth the base does not)
    noise: false                  # true: extra white Gaussian noise per tick (1 kHz) at the sigmas below
    gyro_sigma_radps: 1.0e-3      # gyro, trunk frame [rad/s], [0, 1]
    accel_sigma_mps2: 0.02        # accelerometer, trunk frame [m/s^2], [0, 10]
    q_sigma_rad: 1.4e-5           # leg and arm encoders [rad], [0, 0.1] (one more 17-bit quantisation)
    qd_sigma_radps: 0.02          # joint velocities [rad/s], [0, 1]
    tau_sigma_nm: 1.0             # leg and arm joint torque sensors [N m], [0, 100]
    gyro_bias_radps: [0.0, 0.0, 0.0]   # constant gyro offset, trunk frame [rad/s], each [-1, 1]
    accel_bias_mps2: [0.0, 0.0, 0.0]   # constant accelerometer offset, trunk frame [m/s^2], each [-2, 2]
                                       #   (0.2 m/s^2 sideways reads as a 1.2 deg tilt to a still robot)
    q_bias_rad: 0.0               # the same offset on every leg and arm encoder [rad], [-0.1, 0.1]
    qd_bias_radps: 0.0            # [rad/s], [-1, 1]
    tau_bias_nm: 0.0              # the same offset on every leg and arm torque sensor [N m], [-100, 100]
    stuck_channel: none           # a sensor that holds its reading: none, all, imu (gyro and accelerometer), gyro,
                                  #   accelerometer, torques (every joint torque sensor) or a joint (LF_KFE, J4:
                                  #   its encoder's q and qd and its torque sensor)
    stuck_start_s: 0.0            # from here [s] ...
    stuck_ticks: 0                # ... for this many ticks (0: off), 0..86400000
    dropout_channel: none         # a sensor that reads NaN (the same channels): an encoder's NaN trips the
                                  #   Supervisor within the tick; the EKF coasts through a lost IMU sample
    dropout_start_s: 0.0          # from here [s] ...
    dropout_ticks: 0              # ... for this many ticks (0: off), 0..86400000
  model:                          # the simulated robot differs from the controller's model (which stays nominal)
    trunk_mass_scale: 1.0         # trunk body mass x this (issue level: 0.9, 1.1), [0.5, 2]
    trunk_inertia_scale: 1.0      # trunk principal inertia x this, [0.5, 2]
    com_offset_m: [0.0, 0.0, 0.0] # trunk COM moved by this, trunk frame [m] (issue level: 2 cm), each [-0.1, 0.1]
    arm_payload_kg: 0.0           # unmodelled point mass at the TCP [kg] (issue: 0-2), [0, 4] (Gen3 payload 4 kg)
    leg_mass_scale: 1.0           # every hip, thigh and calf: mass and inertia x this (issue: 0.9, 1.1), [0.5, 2]
  actuator:                       # between the controllers' command and the motors
    delay_ticks: 0                # the motors apply the command of this many ticks (1 ms) ago, 0..5
    scale_joint: none             # a weak actuator (kActuatorNames: LF_HAA .. RH_KFE, J1 .. J7, gripper) ...
    scale: 1.0                    # ... its torque x this, [0, 2]
    limp_joint: none              # a limp actuator (the same names): no torque ...
    limp_start_s: 0.0             # ... from here on [s]
  world:
    kicks: []                     # velocity kicks of the trunk: [{start_s: 3.0, delta_v_mps: [0, 1.0, 0], window_s:
                                  #   0.05}], world frame: a force m_total dv / window_s on the trunk's COM (an
                                  #   impulse of 140 kg x dv: 1 m/s = 140 N s); dv each [-5, 5] m/s, window_s
                                  #   (0, 1] s (default 0.05)
    floor_friction: 0.0           # the floor's sliding friction for every contact with it (0: the scene's 0.8),
                                  #   0 or [0.1, 2] (issue levels 0.4-1.2)
    slip_leg: none                # one foot on a slippery patch (none, LF, RF, LH, RH): its friction ...
    slip_friction: 0.1            # ... this [1], [0.01, 2] ...
    slip_start_s: 0.0             # ... from here on [s]
  imu:                            # a step of the IMU's biases (a shock, a temperature jump)
    step_s: -1.0                  # when [s], [-1, 86400] (< 0: none)
    gyro_step_radps: [0.0, 0.0, 0.0]   # added to the gyro bias, IMU frame [rad/s], each [-1, 1]
    accel_step_mps2: [0.0, 0.0, 0.0]   # added to the accelerometer bias [m/s^2], each [-10, 10]
  camera:                         # on top of camera.drop_probability and camera.latency_s
    drop_probability: 0.0         # each frame also lost with this probability (an independent draw), [0, 0.5]
    latency_s: 0.0                # extra delivery latency [s], [0, 0.15]
    depth_hole_fraction: 0.0      # this fraction of the valid depth pixels reads 0 (invalid), [0, 0.5]
    depth_hole_radius_px: 0       # in discs of this radius (0: single pixels) [px], 0..50
