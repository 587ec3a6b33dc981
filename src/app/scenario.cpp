#include "app/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "arm/postures.h"
#include "model/robot_model.h"

namespace fs = std::filesystem;

namespace sag::app {

namespace {
// Whether `path` names a regular file. A path the system refuses (a name too long, a NUL character) is none;
// fs::is_regular_file(path) would throw std::filesystem::filesystem_error for it.
bool isFile(const std::string& path) {
  std::error_code ec;
  return path.find('\0') == std::string::npos && fs::is_regular_file(path, ec);
}
}  // namespace

std::vector<std::string> scenarioNames() {
  std::vector<std::string> names;
  const fs::path dir = fs::path(sagRoot()) / "config" / "scenarios";
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolveScenario(const std::string& s) {
  const fs::path asPath(s);
  if (isFile(s)) return asPath.string();
  const fs::path named = fs::path(sagRoot()) / "config" / "scenarios" / (s + ".yaml");
  if (isFile(named.string())) return named.string();
  std::string list;
  for (const auto& n : scenarioNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown scenario '" + s + "': not a YAML file and not one of: " + list);
}

namespace {
Eigen::VectorXd vec(const Config& c, const std::string& key, int n) {
  const auto v = c.getVector(key, n);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

int positiveInt(const Config& c, const std::string& key, int max) {
  const int v = c.getInt(key);
  if (v <= 0 || v > max) {
    throw InputError(c.origin(key) + ": key '" + key + "': expected an integer in 1.." + std::to_string(max) +
                     ", got " + std::to_string(v));
  }
  return v;
}

Eigen::Vector3d vec3(const Config& c, const std::string& key) { return vec(c, key, 3); }

void loadLocomotion(const Config& c, Scenario& s) {
  locomotion::LocomotionParams& p = s.control.wbc.locomotion;
  behavior::ScriptParams& script = s.behaviour.script;
  p.gait.step_frequency_hz = c.getPositive("locomotion.gait.step_frequency_hz");
  p.gait.duty_factor = c.getPositive("locomotion.gait.duty_factor");
  if (p.gait.duty_factor <= 0.5 || p.gait.duty_factor >= 1.0) {
    throw InputError(c.origin("locomotion.gait.duty_factor") +
                     ": key 'locomotion.gait.duty_factor': expected a number in (0.5, 1) for a walking trot");
  }
  p.swing.height_m = c.getPositive("locomotion.gait.swing_height_m");
  script.gait_start_s = c.getDouble("locomotion.gait.start_s");
  script.gait_stop_s = c.getDouble("locomotion.gait.stop_s");
  p.trunk.kp_lin = vec3(c, "locomotion.trunk.kp_lin");
  p.trunk.kd_lin = vec3(c, "locomotion.trunk.kd_lin");
  p.trunk.kp_ang = vec3(c, "locomotion.trunk.kp_ang");
  p.trunk.kd_ang = vec3(c, "locomotion.trunk.kd_ang");
  p.trunk.mu = c.getPositive("locomotion.trunk.mu");
  p.trunk.f_min = c.getNonNegative("locomotion.trunk.f_min_n");
  p.trunk.f_max = c.getPositive("locomotion.trunk.f_max_n");
  if (p.trunk.f_max <= p.trunk.f_min) {
    throw InputError(c.origin("locomotion.trunk.f_max_n") + ": key 'locomotion.trunk.f_max_n': expected > f_min_n");
  }
  p.trunk.Q = vec(c, "locomotion.trunk.wrench_weights", 6);
  p.trunk.R = c.getPositive("locomotion.trunk.force_regularisation");
  p.legs.swing_kp = vec3(c, "locomotion.legs.swing_kp");
  p.legs.swing_kd = vec3(c, "locomotion.legs.swing_kd");
  p.legs.stance_kd = c.getNonNegative("locomotion.legs.stance_kd");
  p.foothold.capture_gain = c.getNonNegative("locomotion.foothold.capture_gain");
  p.foothold.max_step_m = c.getPositive("locomotion.foothold.max_step_m");
  control::SupervisorParams& sup = s.control.wbc.supervisor;
  sup.max_tilt_rad = c.getPositive("locomotion.supervisor.max_tilt_deg") * M_PI / 180.0;
  sup.min_height_m = c.getNonNegative("locomotion.supervisor.min_height_m");

  script.command_start_s = c.getNonNegative("command.start_s");
  script.command.vx = c.getDouble("command.vx");
  script.command.vy = c.getDouble("command.vy");
  script.command.yaw_rate = c.getDouble("command.yaw_rate");
  script.yaw_delta_rad = c.getDouble("command.yaw_delta_deg") * M_PI / 180.0;
  script.command.height = c.getPositive("command.height_m");
  script.command.pitch = c.getDouble("command.pitch_deg") * M_PI / 180.0;
  script.max_yaw_rate = p.limits.max_yaw_rate;
  p.initial_height_m = script.command.height;
}

std::string oneOf(const Config& c, const std::string& key, const std::vector<std::string>& options) {
  const std::string v = c.getString(key);
  std::string list;
  for (const auto& o : options) {
    if (v == o) return v;
    list += (list.empty() ? "" : ", ") + o;
  }
  throw InputError(c.origin(key) + ": key '" + key + "': expected one of: " + list + ", got '" + v + "'");
}

void loadArm(const Config& c, Scenario& s) {
  arm::ArmParams& p = s.control.wbc.arm;
  behavior::ScriptParams& script = s.behaviour.script;
  const locomotion::PostureParams& posture = s.control.wbc.posture;
  const std::string mode = oneOf(c, "arm.mode", {"hold", "impedance", "velocity", "full_arm_ibvs"});
  p.mode = mode == "hold"            ? arm::ArmMode::Hold
           : mode == "impedance"     ? arm::ArmMode::Impedance
           : mode == "full_arm_ibvs" ? arm::ArmMode::FullArmIbvs
                                     : arm::ArmMode::Velocity;
  // The ablation's arms servo the camera through all seven joints; the paper's through the wrist.
  s.control.wbc.ibvs.joints = mode == "impedance" ? vision::IbvsParams::Joints::Wrist : vision::IbvsParams::Joints::Arm;
  script.wrist_mode = oneOf(c, "arm.wrist_mode", {"joint", "cartesian"}) == "joint" ? arm::WristMode::Joint
                                                                               : arm::WristMode::Cartesian;
  p.shelbow.kp = vec3(c, "arm.shelbow_kp");
  p.shelbow.kd = vec3(c, "arm.shelbow_kd");
  p.shelbow.null_kp = c.getNonNegative("arm.nullspace_kp");
  p.shelbow.null_kd = c.getNonNegative("arm.nullspace_kd");
  p.shelbow.q_null = s.sim.q_init.segment<kNumShelbowJoints>(kArmJoint);
  p.shelbow_stiff = p.shelbow;
  p.shelbow_stiff.kp = vec3(c, "arm.shelbow_stiff_kp");
  p.shelbow_stiff.kd = vec3(c, "arm.shelbow_stiff_kd");
  p.wrist_joint.kpj = vec3(c, "arm.wrist_kpj");
  p.wrist_joint.kdj = vec3(c, "arm.wrist_kdj");
  const Eigen::VectorXd fkp = vec(c, "arm.full_arm_kpj", kNumArmJoints), fkd = vec(c, "arm.full_arm_kdj", kNumArmJoints);
  for (int j = 0; j < kNumArmJoints; ++j) {
    if (!(fkp[j] >= 0) || !(fkd[j] >= 0)) {
      throw InputError(c.origin("arm.full_arm_kpj") + ": keys 'arm.full_arm_kpj'/'arm.full_arm_kdj': expected " +
                       "seven gains >= 0");
    }
  }
  p.full_arm.kp = fkp;
  p.full_arm.kd = fkd;
  p.wrist_cartesian.kpc = vec3(c, "arm.wrist_kpc");
  p.wrist_cartesian.kdc = vec3(c, "arm.wrist_kdc");
  p.wrist_cartesian.k_roll = c.getNonNegative("arm.wrist_k_roll");
  p.wrist_cartesian.d_roll = c.getNonNegative("arm.wrist_d_roll");
  p.velocity.k_pos = p.velocity.k_rot = c.getPositive("arm.velocity_task_gain");
  p.gripper.open_force_n = posture.gripper_force_n;
  p.gripper.grip_force_n = c.getPositive("arm.grip_force_n");
  script.gripper_close = oneOf(c, "arm.gripper", {"open", "close"}) == "close";
  p.hold_q = posture.q_des;
  const std::string hold = oneOf(c, "arm.hold_posture", {"initial", "home", "retract"});
  if (const auto named = arm::namedPosture(hold)) {
    for (int j = 0; j < kNumArmJoints; ++j) p.hold_q[kArmJoint + j] = (*named)[j];
  }
  p.hold_kp = posture.kp;
  p.hold_kd = posture.kd;
  script.arm_task = oneOf(c, "arm.task", {"hold", "circle"}) == "circle" ? behavior::ArmTask::Circle
                                                                         : behavior::ArmTask::Hold;
  script.circle_radius_m = c.getPositive("arm.circle_radius_m");
  script.circle_period_s = c.getPositive("arm.circle_period_s");
  s.behaviour.wrist_offset_hf = vec3(c, "arm.wrist_offset_hf");
}

void loadVision(const Config& c, Scenario& s) {
  vision::IbvsParams& ibvs = s.control.wbc.ibvs;
  vision::SegmentationParams& seg = s.control.segmentation;
  s.behaviour.script.visual_servo = c.getBool("vision.enabled");
  s.behaviour.script.visual_servo_start_s = c.getNonNegative("vision.start_s");
  s.success.vision_metrics_start_s = c.getNonNegative("vision.metrics_start_s");
  ibvs.law = oneOf(c, "vision.law", {"paper", "joint_space"}) == "paper" ? vision::IbvsParams::Law::Paper
                                                                          : vision::IbvsParams::Law::JointSpace;
  ibvs.lambda = c.getPositive("vision.lambda");
  ibvs.max_qd = c.getPositive("vision.max_qd");
  ibvs.lost_timeout_s = c.getPositive("vision.lost_timeout_s");
  ibvs.compensate_ego_motion = c.getBool("vision.compensate_ego_motion");
  s.control.object_radius_m = c.getNonNegative("vision.object_radius_m");
  s.control.target_feedforward = c.getBool("vision.target_feedforward");
  s.control.target_bridge_s = c.getNonNegative("vision.target_bridge_s");
  s.control.target_meas_noise_m = c.getPositive("vision.target_meas_noise_m");
  const Eigen::VectorXd lo = vec(c, "vision.hsv_min", 3), hi = vec(c, "vision.hsv_max", 3);
  const double top[3] = {180, 255, 255};
  for (int i = 0; i < 3; ++i) {
    if (lo[i] < 0 || hi[i] > top[i] || lo[i] > hi[i]) {
      throw InputError(c.origin("vision.hsv_min") +
                       ": keys 'vision.hsv_min'/'vision.hsv_max': expected 0 <= min <= max <= (180, 255, 255)");
    }
  }
  seg.h_min = static_cast<int>(lo[0]);
  seg.s_min = static_cast<int>(lo[1]);
  seg.v_min = static_cast<int>(lo[2]);
  seg.h_max = static_cast<int>(hi[0]);
  seg.s_max = static_cast<int>(hi[1]);
  seg.v_max = static_cast<int>(hi[2]);
  const bool vision = s.behaviour.script.visual_servo;
  if (vision && !c.getBool("camera.enabled")) {
    throw InputError(c.origin("vision.enabled") + ": key 'vision.enabled': needs camera.enabled: true");
  }
  if (vision && c.getString("arm.mode") == "hold") {
    throw InputError(c.origin("vision.enabled") + ": key 'vision.enabled': needs arm.mode: impedance (eq. 8), " +
                     "full_arm_ibvs or velocity, not hold");
  }
}

void loadBehaviour(const Config& c, Scenario& s) {
  BehaviourSetup& b = s.behaviour;
  b.kind = oneOf(c, "behaviour.kind", {"script", "tree"}) == "tree" ? BehaviourSetup::Kind::Tree
                                                                    : BehaviourSetup::Kind::Script;
  behavior::TreeParams& t = b.tree;
  t.file = c.getString("behaviour.tree");
  if (fs::path(t.file).is_relative()) t.file = sagRoot() + "/" + t.file;
  if (b.kind == BehaviourSetup::Kind::Tree && !isFile(t.file)) {
    throw InputError(c.origin("behaviour.tree") + ": key 'behaviour.tree': no such file " + t.file);
  }
  t.main_tree = c.getString("behaviour.main_tree");
  t.tick_rate_hz = c.getPositive("behaviour.tick_rate_hz");
  behavior::SagParams& p = t.sag;
  p.confirm_frames = positiveInt(c, "sag.confirm_frames", 100);
  p.lost_after_s = c.getPositive("sag.lost_after_s");
  p.stop_depth_m = c.getPositive("sag.stop_depth_m");
  p.arm_move_s = c.getPositive("sag.arm_move_s");
  p.turn_rate_radps = c.getPositive("sag.turn_rate_radps");
  p.heading_gain = c.getPositive("sag.heading_gain");
  p.aligned_rad = c.getPositive("sag.aligned_deg") * M_PI / 180.0;
  p.approach_speed_mps = c.getPositive("sag.approach_speed_mps");
  p.wrist_speed_mps = c.getPositive("sag.wrist_speed_mps");
  p.attempts = positiveInt(c, "sag.attempts", 100);
  p.approach_gain = c.getPositive("sag.approach_gain");
  p.walk_stop_m = c.getPositive("sag.walk_stop_m");
  p.grasp_distance_m = c.getPositive("sag.grasp_distance_m");
  p.grasp_speed_mps = c.getPositive("sag.grasp_speed_mps");
  p.wrist_pull_back_m = c.getNonNegative("sag.wrist_pull_back_m");
  p.wrist_above_object_m = c.getDouble("sag.wrist_above_object_m");
  p.estimate_s = c.getPositive("sag.estimate_s");
  p.place_timeout_s = c.getPositive("sag.place_timeout_s");
  p.settle_s = c.getNonNegative("sag.settle_s");
  p.lean_s = c.getNonNegative("sag.lean_s");
  p.descend_s = c.getPositive("sag.descend_s");
  p.close_s = c.getPositive("sag.close_s");
  p.pad_contact_n = c.getPositive("sag.pad_contact_n");
  behavior::SearchParams& sp = p.search;
  sp.wrist_radius_m = c.getPositive("sag.search.wrist_radius_m");
  sp.wrist_height_m = c.getDouble("sag.search.wrist_height_m");
  sp.limit_a_rad = sp.limit_b_rad = c.getPositive("sag.search.limit_deg") * M_PI / 180.0;
  sp.wrist_rate_rad_s = c.getPositive("sag.search.wrist_rate_radps");
  sp.ee_pitch_rad = c.getDouble("sag.search.ee_pitch_deg") * M_PI / 180.0;
  sp.ee_scan_end_rad = c.getPositive("sag.search.ee_scan_end_deg") * M_PI / 180.0;
  sp.ee_scan_rate_rad_s = c.getPositive("sag.search.ee_scan_rate_radps");
  if (!behavior::searchCircleReachable(sp)) {
    throw InputError(c.origin("sag.search.wrist_radius_m") +
                     ": keys 'sag.search.wrist_radius_m'/'wrist_height_m': the wrist circle is beyond the arm's "
                     "reach (Sec. III-A keeps it inside to avoid the singularity)");
  }
  behavior::GraspParams& gp = p.grasp;
  gp.approach_pitch_rad = c.getDouble("sag.grasp.approach_pitch_deg") * M_PI / 180.0;
  gp.grasp_height_m = c.getDouble("sag.grasp.grasp_height_m");
  gp.pregrasp_back_m = c.getNonNegative("sag.grasp.pregrasp_back_m");
  gp.lift_m = c.getPositive("sag.grasp.lift_m");
  if (b.kind == BehaviourSetup::Kind::Tree && c.getString("arm.mode") == "hold") {
    throw InputError(c.origin("behaviour.kind") + ": key 'behaviour.kind': the SAG tree needs arm.mode: " +
                     "impedance, full_arm_ibvs or velocity, not hold");
  }
}

std::vector<sim::Push> parsePushes(const Config& c) {
  const std::string key = "pushes";
  const YAML::Node& node = c.getNode(key);
  std::vector<sim::Push> out;
  if (!node.IsSequence()) {
    throw InputError(c.origin(key) + ": key 'pushes': expected a list of {body, force, start_s, duration_s}");
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& p = node[i];
    const std::string where = c.origin(key) + ": key 'pushes[" + std::to_string(i) + "]'";
    try {
      const bool has_body = p.IsMap() && p["body"], has_site = p.IsMap() && p["site"];
      if (!p.IsMap() || has_body == has_site || !p["force"] || !p["start_s"] || !p["duration_s"] || p.size() != 4) {
        throw InputError(where + ": expected exactly {body or site, force: [fx, fy, fz], start_s, duration_s}");
      }
      sim::Push push;
      if (has_body) push.body = p["body"].as<std::string>();
      if (has_site) push.site = p["site"].as<std::string>();
      const auto f = p["force"].as<std::vector<double>>();
      if (f.size() != 3) throw InputError(where + ": force: expected 3 numbers [N], world frame");
      push.force = Eigen::Vector3d(f[0], f[1], f[2]);
      push.start_s = p["start_s"].as<double>();
      push.duration_s = p["duration_s"].as<double>();
      if (!(push.start_s >= 0) || !(push.duration_s > 0) || !std::isfinite(push.start_s + push.duration_s) ||
          !push.force.allFinite()) {
        throw InputError(where + ": expected finite start_s >= 0 and duration_s > 0, and a finite force");
      }
      out.push_back(push);
    } catch (const YAML::Exception&) {
      throw InputError(where + ": expected {body: name, force: [fx, fy, fz], start_s: s, duration_s: s}");
    }
  }
  return out;
}
std::vector<sim::ObjectMove> parseObjectMoves(const Config& c) {
  const std::string key = "objects.moves";
  const YAML::Node& node = c.getNode(key);
  if (!node.IsSequence()) {
    throw InputError(c.origin(key) + ": key 'objects.moves': expected a list of {start_s, duration_s, to: [x, y, z]}");
  }
  std::vector<sim::ObjectMove> out;
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& m = node[i];
    const std::string where = c.origin(key) + ": key 'objects.moves[" + std::to_string(i) + "]'";
    try {
      if (!m.IsMap() || !m["start_s"] || !m["duration_s"] || !m["to"] || m.size() != (m["lift_m"] ? 4u : 3u)) {
        throw InputError(where + ": expected exactly {start_s, duration_s, to: [x, y, z]} and optionally lift_m");
      }
      sim::ObjectMove mv;
      mv.start_s = m["start_s"].as<double>();
      mv.duration_s = m["duration_s"].as<double>();
      const auto to = m["to"].as<std::vector<double>>();
      if (to.size() != 3) throw InputError(where + ": to: expected 3 numbers [m], world frame");
      mv.to = Eigen::Vector3d(to[0], to[1], to[2]);
      if (m["lift_m"]) mv.lift_m = m["lift_m"].as<double>();
      if (!(mv.start_s >= 0) || !(mv.duration_s > 0) || !mv.to.allFinite() || !(mv.lift_m >= 0)) {
        throw InputError(where + ": expected start_s >= 0, duration_s > 0, lift_m >= 0 and a finite target");
      }
      out.push_back(mv);
    } catch (const YAML::Exception&) {
      throw InputError(where + ": expected {start_s: s, duration_s: s, to: [x, y, z]}");
    }
  }
  return out;
}
}  // namespace

Scenario loadScenario(const std::string& name_or_path, const std::vector<std::string>& sets) {
  const std::string file = resolveScenario(name_or_path);
  const Config defaults = Config::loadDefaults(sagRoot() + "/config/defaults.yaml");
  return loadScenarioFromText(readTextFile(file), file, sets, defaults);
}

Scenario loadScenarioFromText(const std::string& text, const std::string& source, const std::vector<std::string>& sets,
                              const Config& defaults) {
  Scenario s;
  s.file = source;
  s.name = fs::path(s.file).stem().string();
  s.config = Config::fromText(text, source, defaults);
  for (const auto& a : sets) s.config.set(a);
  const Config& c = s.config;

  s.description = c.getString("scenario.description");
  SimSetup& sim = s.sim;
  control::WholeBodyParams& wbc = s.control.wbc;
  sim.scene_path = c.getString("scenario.scene");
  if (fs::path(sim.scene_path).is_relative()) sim.scene_path = sagRoot() + "/" + sim.scene_path;
  if (!isFile(sim.scene_path)) {
    throw InputError(c.origin("scenario.scene") + ": key 'scenario.scene': no such file " + sim.scene_path);
  }
  sim.duration_s = c.getPositive("scenario.duration_s");
  const int seed = c.getInt("scenario.seed");
  if (seed < 0) throw InputError(c.origin("scenario.seed") + ": key 'scenario.seed': expected an integer >= 0");
  sim.seed = static_cast<unsigned>(seed);
  wbc.kind = oneOf(c, "scenario.controller", {"posture", "locomotion"}) == "posture"
                 ? control::WholeBodyParams::Kind::Posture
                 : control::WholeBodyParams::Kind::Locomotion;

  sim.base_position = vec(c, "robot.base_position", 3);
  sim.base_yaw_rad = c.getDouble("robot.base_yaw_deg") * M_PI / 180.0;
  const Eigen::VectorXd leg = vec(c, "robot.leg_joints", 3);
  const Eigen::VectorXd arm = vec(c, "robot.arm_joints", kNumArmJoints);
  const double open = c.getNonNegative("robot.gripper_opening_m");
  for (int l = 0; l < kNumLegs; ++l) sim.q_init.segment<3>(kLegJoint + 3 * l) = leg;
  sim.q_init.segment<kNumArmJoints>(kArmJoint) = arm;
  sim.q_init.segment<2>(kGripperJoint).setConstant(std::min(open, 0.0425));
  wbc.q_home = sim.q_init;
  sim.stool_xy = vec(c, "objects.stool_position", 2);
  sim.bottle_position = vec(c, "objects.bottle_position", 3);
  sim.stool2_xy = vec(c, "objects.stool2_position", 2);
  sim.object_moves = parseObjectMoves(c);

  const Eigen::VectorXd lkp = vec(c, "posture.leg_kp", 3), lkd = vec(c, "posture.leg_kd", 3);
  const Eigen::VectorXd akp = vec(c, "posture.arm_kp", kNumArmJoints), akd = vec(c, "posture.arm_kd", kNumArmJoints);
  locomotion::PostureParams& posture = wbc.posture;
  posture.q_des = sim.q_init;
  for (int l = 0; l < kNumLegs; ++l) {
    posture.kp.segment<3>(3 * l) = lkp;
    posture.kd.segment<3>(3 * l) = lkd;
  }
  posture.kp.segment<kNumArmJoints>(kArmJoint) = akp;
  posture.kd.segment<kNumArmJoints>(kArmJoint) = akd;
  posture.gripper_force_n = c.getDouble("posture.gripper_force_n");

  loadLocomotion(c, s);
  loadArm(c, s);

  sim.camera_enabled = c.getBool("camera.enabled");
  sim.camera_width = positiveInt(c, "camera.width", 1280);
  sim.camera_height = positiveInt(c, "camera.height", 720);
  sim.camera_sensor.rate_hz = c.getPositive("camera.rate_hz");
  sim.camera_sensor.latency_s = c.getNonNegative("camera.latency_s");
  sim.camera_sensor.noise_scale = c.getNonNegative("camera.depth_noise_scale");
  sim.camera_sensor.drop_probability = c.getNonNegative("camera.drop_probability");
  if (sim.camera_sensor.drop_probability > 1.0) {
    throw InputError(c.origin("camera.drop_probability") + ": key 'camera.drop_probability': expected 0..1");
  }
  sim.camera_sensor.seed = sim.seed;
  loadVision(c, s);
  loadBehaviour(c, s);
  OutputSetup& out = s.outputs;
  out.video_enabled = c.getBool("video.enabled");
  out.video_fps = c.getPositive("video.fps");
  out.video_width = positiveInt(c, "video.width", 1280) / 2 * 2;  // H.264 wants even sizes
  out.video_height = positiveInt(c, "video.height", 720) / 2 * 2;
  out.view_distance_m = c.getPositive("video.distance_m");
  out.view_azimuth_deg = c.getDouble("video.azimuth_deg");
  out.view_elevation_deg = c.getDouble("video.elevation_deg");
  out.log_rate_hz = c.getPositive("log.rate_hz");
  Criteria& crit = s.success;
  crit.checks.clear();
  const YAML::Node& checks = c.getNode("success.checks");
  static const std::vector<std::string> kChecks = {"height", "tilt", "drift", "speed", "heading", "recovered",
                                                   "stiffness", "wrist", "centred", "in_view", "grasped", "behaviour",
                                                   "recentred"};
  if (!checks.IsSequence()) throw InputError(c.origin("success.checks") + ": key 'success.checks': expected a list");
  for (const auto& item : checks) {
    const std::string name = item.IsScalar() ? item.Scalar() : "";
    if (std::find(kChecks.begin(), kChecks.end(), name) == kChecks.end()) {
      throw InputError(c.origin("success.checks") + ": key 'success.checks': unknown check '" + name +
                       "', expected any of: height, tilt, drift, speed, heading, recovered, stiffness, wrist, centred, in_view, "
                       "grasped, behaviour, recentred");
    }
    crit.checks.push_back(name);
  }
  crit.max_drift_m = c.getPositive("success.max_drift_m");
  crit.speed_tolerance_rel = c.getPositive("success.speed_tolerance_rel");
  crit.heading_tolerance_deg = c.getPositive("success.heading_tolerance_deg");
  crit.stiffness_tolerance_rel = c.getPositive("success.stiffness_tolerance_rel");
  crit.max_wrist_error_mm = c.getPositive("success.max_wrist_error_mm");
  crit.max_time_to_center_s = c.getPositive("success.max_time_to_center_s");
  crit.max_recenter_time_s = c.getPositive("success.max_recenter_time_s");
  crit.max_feature_err = c.getPositive("success.max_feature_err");
  crit.max_base_height_error_m = c.getPositive("success.max_base_height_error_m");
  crit.max_tilt_deg = c.getPositive("success.max_tilt_deg");
  crit.settle_s = c.getNonNegative("success.settle_s");
  crit.min_lift_m = c.getPositive("success.min_lift_m");
  crit.hold_s = c.getPositive("success.hold_s");
  sim.fall_min_height_m = c.getNonNegative("fall.min_base_height_m");
  sim.fall_max_tilt_deg = c.getPositive("fall.max_tilt_deg");
  sim.pushes = parsePushes(c);
  loadPeople(c, sim);
  return s;
}

}  // namespace sag::app
