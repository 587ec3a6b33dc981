#include "app/scenario.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <iterator>

#include "robot/arm/postures.h"
#include "robot/model/robot_model.h"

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
using namespace ranges;

Eigen::VectorXd vec(const Config& c, const std::string& key, int n, const Range& range) {
  const auto v = c.getVectorInRange(key, n, range);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

Eigen::Vector3d vec3(const Config& c, const std::string& key, const Range& range) { return vec(c, key, 3, range); }

// A field of a list item (pushes[i], objects.moves[i]) in its range, else "<where>: <field>: expected ...".
double inRange(double v, const Range& range, const std::string& where, const std::string& field) {
  if (!range.contains(v)) {
    throw InputError(where + ": " + field + ": expected a number in " + range.text() + ", got " + numberText(v));
  }
  return v;
}

void loadLocomotion(const Config& c, Scenario& s) {
  locomotion::LocomotionParams& p = s.robot.wbc.locomotion;
  behavior::ScriptParams& script = s.robot.behaviour.script;
  p.gait.step_frequency_hz = c.getInRange("locomotion.gait.step_frequency_hz", Range::leftOpen(0, 10));
  p.gait.duty_factor = c.getInRange("locomotion.gait.duty_factor", Range::open(0.5, 1));  // a walking trot
  p.swing.height_m = c.getInRange("locomotion.gait.swing_height_m", Range::leftOpen(0, 0.5));
  script.gait_start_s = c.getInRange("locomotion.gait.start_s", kTimeOrNever);
  script.gait_stop_s = c.getInRange("locomotion.gait.stop_s", kTimeOrNever);
  p.trunk.kp_lin = vec3(c, "locomotion.trunk.kp_lin", kGain);
  p.trunk.kd_lin = vec3(c, "locomotion.trunk.kd_lin", kGain);
  p.trunk.kp_ang = vec3(c, "locomotion.trunk.kp_ang", kGain);
  p.trunk.kd_ang = vec3(c, "locomotion.trunk.kd_ang", kGain);
  p.trunk.mu = c.getInRange("locomotion.trunk.mu", Range::leftOpen(0, 2));
  p.trunk.f_min = c.getInRange("locomotion.trunk.f_min_n", kForce);
  p.trunk.f_max = c.getInRange("locomotion.trunk.f_max_n", Range::leftOpen(0, kMaxForce));
  if (p.trunk.f_max <= p.trunk.f_min) {
    throw InputError(c.origin("locomotion.trunk.f_max_n") + ": key 'locomotion.trunk.f_max_n': expected > f_min_n");
  }
  p.trunk.Q = vec(c, "locomotion.trunk.wrench_weights", 6, Range::closed(0, 1e6));
  p.trunk.R = c.getInRange("locomotion.trunk.force_regularisation", Range::leftOpen(0, 1e3));
  p.legs.swing_kp = vec3(c, "locomotion.legs.swing_kp", kGain);
  p.legs.swing_kd = vec3(c, "locomotion.legs.swing_kd", kGain);
  p.legs.stance_kd = c.getInRange("locomotion.legs.stance_kd", kGain);
  p.foothold.capture_gain = c.getInRange("locomotion.foothold.capture_gain", Range::closed(0, 10));
  p.foothold.max_step_m = c.getInRange("locomotion.foothold.max_step_m", Range::leftOpen(0, 2));
  control::SupervisorParams& sup = s.robot.wbc.supervisor;
  sup.max_tilt_rad = c.getInRange("locomotion.supervisor.max_tilt_deg", Range::leftOpen(0, 90)) * M_PI / 180.0;
  sup.min_height_m = c.getInRange("locomotion.supervisor.min_height_m", Range::closed(0, 2));
  auto monitor = [&](control::Monitor m) -> control::MonitorParams& {
    control::MonitorParams& mp = sup.monitors[static_cast<int>(m)];
    const std::string key = "supervisor." + std::string(control::toString(m));
    mp.enabled = c.getBool(key + ".enabled");
    mp.fail = c.getBool(key + ".fail");
    return mp;
  };
  monitor(control::Monitor::JointPosition).limit = c.getInRange("supervisor.joint_position.margin_rad", Range::closed(0, 1));
  monitor(control::Monitor::JointVelocity).limit =
      c.getInRange("supervisor.joint_velocity.margin_rad_s", Range::closed(0, 100));
  sup.velocity_brake_gain = c.getInRange("supervisor.joint_velocity.brake_gain", Range::closed(0, 1e4));
  monitor(control::Monitor::TorqueRate).limit =
      c.getInRange("supervisor.torque_rate.arm_limit_nm_s", Range::leftOpen(0, 1e7));
  sup.leg_torque_rate_limit = c.getInRange("supervisor.torque_rate.leg_limit_nm_s", Range::closed(0, 1e7));
  sup.enforce_torque_rate = c.getBool("supervisor.torque_rate.enforce");
  monitor(control::Monitor::FootForce).limit = c.getInRange("supervisor.foot_force.limit_n", Range::leftOpen(0, 1e6));
  monitor(control::Monitor::ArmFollowing).limit =
      c.getInRange("supervisor.arm_following.limit_deg", Range::leftOpen(0, 180)) * M_PI / 180.0;
  sup.min_hold_s = c.getInRange("supervisor.arm_following.min_hold_s", Range::closed(0, 10));
  monitor(control::Monitor::QpInfeasible);
  monitor(control::Monitor::QpIterations);

  script.command_start_s = c.getInRange("command.start_s", kTime);
  script.command.vx = c.getInRange("command.vx", kSpeed);
  script.command.vy = c.getInRange("command.vy", kSpeed);
  script.command.yaw_rate = c.getInRange("command.yaw_rate", kYawRate);
  script.yaw_delta_rad = c.getInRange("command.yaw_delta_deg", Range::closed(-3600, 3600)) * M_PI / 180.0;
  script.command.height = c.getInRange("command.height_m", Range::leftOpen(0, 2));
  script.command.pitch = c.getInRange("command.pitch_deg", Range::closed(-90, 90)) * M_PI / 180.0;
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
  arm::ArmParams& p = s.robot.wbc.arm;
  behavior::ScriptParams& script = s.robot.behaviour.script;
  const locomotion::PostureParams& posture = s.robot.wbc.posture;
  const std::string mode = oneOf(c, "arm.mode", {"hold", "impedance", "velocity", "full_arm_ibvs"});
  p.mode = mode == "hold"            ? arm::ArmMode::Hold
           : mode == "impedance"     ? arm::ArmMode::Impedance
           : mode == "full_arm_ibvs" ? arm::ArmMode::FullArmIbvs
                                     : arm::ArmMode::Velocity;
  // The ablation's arms servo the camera through all seven joints; the paper's through the wrist.
  s.robot.wbc.ibvs.joints = mode == "impedance" ? vision::IbvsParams::Joints::Wrist : vision::IbvsParams::Joints::Arm;
  script.wrist_mode = oneOf(c, "arm.wrist_mode", {"joint", "cartesian"}) == "joint" ? arm::WristMode::Joint
                                                                               : arm::WristMode::Cartesian;
  p.shelbow.kp = vec3(c, "arm.shelbow_kp", kGain);
  p.shelbow.kd = vec3(c, "arm.shelbow_kd", kGain);
  p.shelbow.null_kp = c.getInRange("arm.nullspace_kp", kGain);
  p.shelbow.null_kd = c.getInRange("arm.nullspace_kd", kGain);
  p.shelbow.q_null = s.sim.q_init.segment<kNumShelbowJoints>(kArmJoint);
  p.shelbow_stiff = p.shelbow;
  p.shelbow_stiff.kp = vec3(c, "arm.shelbow_stiff_kp", kGain);
  p.shelbow_stiff.kd = vec3(c, "arm.shelbow_stiff_kd", kGain);
  p.wrist_joint.kpj = vec3(c, "arm.wrist_kpj", kGain);
  p.wrist_joint.kdj = vec3(c, "arm.wrist_kdj", kGain);
  p.full_arm.kp = vec(c, "arm.full_arm_kpj", kNumArmJoints, kGain);
  p.full_arm.kd = vec(c, "arm.full_arm_kdj", kNumArmJoints, kGain);
  p.wrist_cartesian.kpc = vec3(c, "arm.wrist_kpc", kGain);
  p.wrist_cartesian.kdc = vec3(c, "arm.wrist_kdc", kGain);
  p.wrist_cartesian.k_roll = c.getInRange("arm.wrist_k_roll", kGain);
  p.wrist_cartesian.d_roll = c.getInRange("arm.wrist_d_roll", kGain);
  p.velocity.k_pos = p.velocity.k_rot = c.getInRange("arm.velocity_task_gain", Range::leftOpen(0, 100));
  p.gripper.open_force_n = posture.gripper_force_n;
  p.gripper.grip_force_n = c.getInRange("arm.grip_force_n", Range::leftOpen(0, 235));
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
  script.circle_radius_m = c.getInRange("arm.circle_radius_m", Range::leftOpen(0, 1));
  script.circle_period_s = c.getInRange("arm.circle_period_s", kDuration);
  s.robot.behaviour.wrist_offset_hf = vec3(c, "arm.wrist_offset_hf", Range::closed(-1, 1));
}

void loadVision(const Config& c, Scenario& s) {
  vision::IbvsParams& ibvs = s.robot.wbc.ibvs;
  vision::SegmentationParams& seg = s.robot.perception.segmentation;
  s.robot.behaviour.script.visual_servo = c.getBool("vision.enabled");
  s.robot.behaviour.script.visual_servo_start_s = c.getInRange("vision.start_s", kTime);
  s.success.vision_metrics_start_s = c.getInRange("vision.metrics_start_s", kTime);
  ibvs.law = oneOf(c, "vision.law", {"paper", "joint_space"}) == "paper" ? vision::IbvsParams::Law::Paper
                                                                          : vision::IbvsParams::Law::JointSpace;
  ibvs.lambda = c.getInRange("vision.lambda", Range::leftOpen(0, 100));
  ibvs.max_qd = c.getInRange("vision.max_qd", Range::leftOpen(0, 10));
  ibvs.lost_timeout_s = c.getInRange("vision.lost_timeout_s", kDuration);
  ibvs.compensate_ego_motion = c.getBool("vision.compensate_ego_motion");
  s.robot.perception.object_radius_m = c.getInRange("vision.object_radius_m", Range::closed(0, 1));
  s.robot.perception.object_height_m = c.getInRange("vision.object_height_m", Range::closed(0, 10));
  s.robot.perception.target_feedforward = c.getBool("vision.target_feedforward");
  s.robot.perception.bridge_s = c.getInRange("vision.target_bridge_s", Range::closed(0, 10));
  s.robot.perception.estimator.meas_noise_m = c.getInRange("vision.target_meas_noise_m", Range::leftOpen(0, 10));
  vision::TargetSelectParams& sel = s.robot.perception.select;
  sel.size_ratio_max = c.getInRange("vision.select.size_ratio_max", Range::closed(1, 100));
  sel.gate_m = c.getInRange("vision.select.gate_m", Range::leftOpen(0, kFar));
  sel.gate_speed_mps = c.getInRange("vision.select.gate_speed_mps", Range::closed(0, 100));
  sel.memory_s = c.getInRange("vision.select.memory_s", Range::closed(0, kDay));
  sel.same_object_m = c.getInRange("vision.select.same_object_m", Range::closed(0, kFar));
  sel.partial_extent_tol = c.getInRange("vision.select.partial_extent_tol", Range::closed(-1, 10));
  // Missing frames (issue 11): the frame period is the camera's.
  vision::FrameTimingParams& ft = ibvs.frames;
  ft.period_s = 1.0 / s.sim.camera_sensor.rate_hz;
  ft.slack = c.getInRange("vision.frame_slack", Range::closed(0, 10));
  ft.hold_frames = c.getIntInRange("vision.hold_frames", 0, 1000);
  ft.decay_tau_s = c.getInRange("vision.hold_decay_s", Range::leftOpen(0, 10));
  const Eigen::VectorXd lo = vec(c, "vision.hsv_min", 3, Range::closed(0, 255)), hi = vec(c, "vision.hsv_max", 3, Range::closed(0, 255));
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
  seg.occluder_margin_m = c.getInRange("vision.occluder_margin_m", Range::closed(0, 10));
  const bool vision = s.robot.behaviour.script.visual_servo;
  if (vision && !c.getBool("camera.enabled")) {
    throw InputError(c.origin("vision.enabled") + ": key 'vision.enabled': needs camera.enabled: true");
  }
  if (vision && c.getString("arm.mode") == "hold") {
    throw InputError(c.origin("vision.enabled") + ": key 'vision.enabled': needs arm.mode: impedance (eq. 8), " +
                     "full_arm_ibvs or velocity, not hold");
  }
}

void loadBehaviour(const Config& c, Scenario& s) {
  BehaviourParams& b = s.robot.behaviour;
  b.kind = oneOf(c, "behaviour.kind", {"script", "tree"}) == "tree" ? BehaviourParams::Kind::Tree
                                                                    : BehaviourParams::Kind::Script;
  behavior::TreeParams& t = b.tree;
  t.file = c.getString("behaviour.tree");
  if (fs::path(t.file).is_relative()) t.file = sagRoot() + "/" + t.file;
  if (b.kind == BehaviourParams::Kind::Tree && !isFile(t.file)) {
    throw InputError(c.origin("behaviour.tree") + ": key 'behaviour.tree': no such file " + t.file);
  }
  t.main_tree = c.getString("behaviour.main_tree");
  t.tick_rate_hz = c.getInRange("behaviour.tick_rate_hz", Range::leftOpen(0, 1000));
  behavior::SagParams& p = t.sag;
  p.confirm_frames = c.getIntInRange("sag.confirm_frames", 1, 100);
  p.lost_after_s = c.getInRange("sag.lost_after_s", kDuration);
  p.stop_depth_m = c.getInRange("sag.stop_depth_m", Range::leftOpen(0, 10));
  p.arm_move_s = c.getInRange("sag.arm_move_s", kDuration);
  p.place_move_s = c.getInRange("sag.place_move_s", kDuration);
  p.turn_rate_radps = c.getInRange("sag.turn_rate_radps", Range::leftOpen(0, 10));
  p.heading_gain = c.getInRange("sag.heading_gain", Range::leftOpen(0, 100));
  p.aligned_rad = c.getInRange("sag.aligned_deg", Range::leftOpen(0, 180)) * M_PI / 180.0;
  p.approach_speed_mps = c.getInRange("sag.approach_speed_mps", Range::leftOpen(0, 5));
  p.back_off_speed_mps = c.getInRange("sag.back_off_speed_mps", Range::leftOpen(0, 5));
  p.wrist_speed_mps = c.getInRange("sag.wrist_speed_mps", Range::leftOpen(0, 5));
  p.attempts = c.getIntInRange("sag.attempts", 1, 100);
  p.approach_gain = c.getInRange("sag.approach_gain", Range::leftOpen(0, 100));
  p.walk_stop_m = c.getInRange("sag.walk_stop_m", Range::leftOpen(0, kFar));
  p.grasp_distance_m = c.getInRange("sag.grasp_distance_m", Range::leftOpen(0, 2));
  p.grasp_speed_mps = c.getInRange("sag.grasp_speed_mps", Range::leftOpen(0, 5));
  p.wrist_pull_back_m = c.getInRange("sag.wrist_pull_back_m", Range::closed(0, 2));
  p.wrist_above_object_m = c.getInRange("sag.wrist_above_object_m", Range::closed(-2, 2));
  p.estimate_s = c.getInRange("sag.estimate_s", kDuration);
  p.place_timeout_s = c.getInRange("sag.place_timeout_s", kDuration);
  p.settle_s = c.getInRange("sag.settle_s", kTime);
  p.lean_s = c.getInRange("sag.lean_s", kTime);
  p.descend_s = c.getInRange("sag.descend_s", kDuration);
  p.close_s = c.getInRange("sag.close_s", kDuration);
  p.pad_contact_n = c.getInRange("sag.pad_contact_n", Range::leftOpen(0, 1000));
  behavior::SearchParams& sp = p.search;
  sp.wrist_radius_m = c.getInRange("sag.search.wrist_radius_m", Range::leftOpen(0, 2));
  sp.wrist_height_m = c.getInRange("sag.search.wrist_height_m", Range::closed(-2, 2));
  sp.limit_a_rad = sp.limit_b_rad = c.getInRange("sag.search.limit_deg", Range::leftOpen(0, 180)) * M_PI / 180.0;
  sp.wrist_rate_rad_s = c.getInRange("sag.search.wrist_rate_radps", Range::leftOpen(0, 10));
  sp.ee_pitch_rad = c.getInRange("sag.search.ee_pitch_deg", Range::closed(-90, 90)) * M_PI / 180.0;
  sp.ee_scan_end_rad = c.getInRange("sag.search.ee_scan_end_deg", Range::leftOpen(0, 360)) * M_PI / 180.0;
  sp.ee_scan_rate_rad_s = c.getInRange("sag.search.ee_scan_rate_radps", Range::leftOpen(0, 10));
  if (!behavior::searchCircleReachable(sp)) {
    throw InputError(c.origin("sag.search.wrist_radius_m") +
                     ": keys 'sag.search.wrist_radius_m'/'wrist_height_m': the wrist circle is beyond the arm's "
                     "reach (Sec. III-A keeps it inside to avoid the singularity)");
  }
  behavior::GraspParams& gp = p.grasp;
  gp.approach_pitch_rad = c.getInRange("sag.grasp.approach_pitch_deg", Range::closed(-90, 90)) * M_PI / 180.0;
  gp.grasp_height_m = c.getInRange("sag.grasp.grasp_height_m", Range::closed(-1, 1));
  gp.pregrasp_back_m = c.getInRange("sag.grasp.pregrasp_back_m", Range::closed(0, 1));
  gp.lift_m = c.getInRange("sag.grasp.lift_m", Range::leftOpen(0, 2));
  if (b.kind == BehaviourParams::Kind::Tree && c.getString("arm.mode") == "hold") {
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
      for (int k = 0; k < 3; ++k) {
        // A test instrument more than a person: up to forces that make MuJoCo reset the state (test_scenario_stand).
        push.force[k] = inRange(f[k], Range::closed(-1e12, 1e12), where, "force[" + std::to_string(k) + "]");
      }
      push.start_s = inRange(p["start_s"].as<double>(), kTime, where, "start_s");
      push.duration_s = inRange(p["duration_s"].as<double>(), kDuration, where, "duration_s");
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
      mv.start_s = inRange(m["start_s"].as<double>(), kTime, where, "start_s");
      mv.duration_s = inRange(m["duration_s"].as<double>(), kDuration, where, "duration_s");
      const auto to = m["to"].as<std::vector<double>>();
      if (to.size() != 3) throw InputError(where + ": to: expected 3 numbers [m], world frame");
      for (int k = 0; k < 3; ++k) mv.to[k] = inRange(to[k], kPosition, where, "to[" + std::to_string(k) + "]");
      if (m["lift_m"]) mv.lift_m = inRange(m["lift_m"].as<double>(), Range::closed(0, 10), where, "lift_m");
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
  control::WholeBodyParams& wbc = s.robot.wbc;
  sim.scene_path = c.getString("scenario.scene");
  if (fs::path(sim.scene_path).is_relative()) sim.scene_path = sagRoot() + "/" + sim.scene_path;
  if (!isFile(sim.scene_path)) {
    throw InputError(c.origin("scenario.scene") + ": key 'scenario.scene': no such file " + sim.scene_path);
  }
  sim.duration_s = c.getInRange("scenario.duration_s", kDuration);
  const int seed = c.getIntInRange("scenario.seed", 0, INT_MAX);
  sim.seed = static_cast<unsigned>(seed);
  wbc.kind = oneOf(c, "scenario.controller", {"posture", "locomotion"}) == "posture"
                 ? control::WholeBodyParams::Kind::Posture
                 : control::WholeBodyParams::Kind::Locomotion;

  sim.base_position = vec(c, "robot.base_position", 3, kPosition);
  sim.base_yaw_rad = c.getInRange("robot.base_yaw_deg", kAngleDeg) * M_PI / 180.0;
  const Eigen::VectorXd leg = vec(c, "robot.leg_joints", 3, kJointRad);
  const Eigen::VectorXd arm = vec(c, "robot.arm_joints", kNumArmJoints, kJointRad);
  const double open = c.getInRange("robot.gripper_opening_m", Range::closed(0, 0.0425));
  for (int l = 0; l < kNumLegs; ++l) sim.q_init.segment<3>(kLegJoint + 3 * l) = leg;
  sim.q_init.segment<kNumArmJoints>(kArmJoint) = arm;
  sim.q_init.segment<2>(kGripperJoint).setConstant(open);
  wbc.q_home = sim.q_init;
  sim.stool_xy = vec(c, "objects.stool_position", 2, kPosition);
  sim.bottle_position = vec(c, "objects.bottle_position", 3, kPosition);
  sim.stool2_xy = vec(c, "objects.stool2_position", 2, kPosition);
  sim.distractor_enabled = c.getBool("objects.distractor_enabled");
  sim.distractor_position = vec3(c, "objects.distractor_position", kPosition);
  if (!sim.distractor_enabled) sim.distractor_position = SimSetup::kDistractorParked;
  sim.object_moves = parseObjectMoves(c);

  const Eigen::VectorXd lkp = vec(c, "posture.leg_kp", 3, kGain), lkd = vec(c, "posture.leg_kd", 3, kGain);
  const Eigen::VectorXd akp = vec(c, "posture.arm_kp", kNumArmJoints, kGain), akd = vec(c, "posture.arm_kd", kNumArmJoints, kGain);
  locomotion::PostureParams& posture = wbc.posture;
  posture.q_des = sim.q_init;
  for (int l = 0; l < kNumLegs; ++l) {
    posture.kp.segment<3>(3 * l) = lkp;
    posture.kd.segment<3>(3 * l) = lkd;
  }
  posture.kp.segment<kNumArmJoints>(kArmJoint) = akp;
  posture.kd.segment<kNumArmJoints>(kArmJoint) = akd;
  posture.gripper_force_n = c.getInRange("posture.gripper_force_n", Range::closed(-235, 235));

  loadLocomotion(c, s);
  loadArm(c, s);

  sim.camera_enabled = c.getBool("camera.enabled");
  sim.camera_width = c.getIntInRange("camera.width", 1, 1280);
  sim.camera_height = c.getIntInRange("camera.height", 1, 720);
  sim.camera_render_threads = c.getIntInRange("camera.render_threads", 0, 4);
  sim.camera_textures = c.getBool("camera.textures");
  sim.camera_sensor.rate_hz = c.getInRange("camera.rate_hz", Range::leftOpen(0, 1000));
  sim.camera_sensor.latency_s = c.getInRange("camera.latency_s", Range::closed(0, 10));
  sim.camera_sensor.noise_scale = c.getInRange("camera.depth_noise_scale", Range::closed(0, 100));
  sim.camera_sensor.drop_probability = c.getInRange("camera.drop_probability", Range::closed(0, 1));
  sim.camera_sensor.seed = sim.seed;
  loadFaults(c, sim);
  // The robot's computer knows its camera as its driver describes it.
  s.robot.model_file = robotModelPath();
  s.robot.q_home = sim.q_init;
  s.robot.camera.width = sim.camera_width;
  s.robot.camera.height = sim.camera_height;
  s.robot.camera.min_depth_m = sim.camera_sensor.min_depth_m;
  s.robot.camera.max_latency_s = sim.camera_sensor.totalLatency();
  loadVision(c, s);
  loadBehaviour(c, s);
  OutputSetup& out = s.outputs;
  out.video_enabled = c.getBool("video.enabled");
  out.video_fps = c.getInRange("video.fps", Range::leftOpen(0, 240));
  out.video_thread = c.getBool("video.render_thread");
  out.video_preset = oneOf(c, "video.preset", {std::begin(sim::VideoWriter::kPresets), std::end(sim::VideoWriter::kPresets)});
  out.video_width = c.getIntInRange("video.width", 1, 1280) / 2 * 2;  // H.264 wants even sizes
  out.video_height = c.getIntInRange("video.height", 1, 720) / 2 * 2;
  out.view_distance_m = c.getInRange("video.distance_m", Range::leftOpen(0, kFar));
  out.view_azimuth_deg = c.getInRange("video.azimuth_deg", kAngleDeg);
  out.view_elevation_deg = c.getInRange("video.elevation_deg", Range::closed(-90, 90));
  out.log_rate_hz = c.getInRange("log.rate_hz", Range::leftOpen(0, 1000));
  Criteria& crit = s.success;
  crit.checks.clear();
  const YAML::Node& checks = c.getNode("success.checks");
  if (!checks.IsSequence()) throw InputError(c.origin("success.checks") + ": key 'success.checks': expected a list");
  for (const auto& item : checks) {
    const std::string name = item.IsScalar() ? item.Scalar() : "";
    const auto* it = std::find(std::begin(kCheckNames), std::end(kCheckNames), name);
    if (it == std::end(kCheckNames)) {
      std::string all;
      for (const char* n : kCheckNames) all += (all.empty() ? "" : ", ") + std::string(n);
      throw InputError(c.origin("success.checks") + ": key 'success.checks': unknown check '" + name +
                       "', expected any of: " + all);
    }
    crit.checks.push_back(static_cast<Check>(it - std::begin(kCheckNames)));
  }
  crit.max_drift_m = c.getInRange("success.max_drift_m", Range::leftOpen(0, kFar));
  crit.speed_tolerance_rel = c.getInRange("success.speed_tolerance_rel", Range::leftOpen(0, 10));
  crit.heading_tolerance_deg = c.getInRange("success.heading_tolerance_deg", Range::leftOpen(0, 360));
  crit.stiffness_tolerance_rel = c.getInRange("success.stiffness_tolerance_rel", Range::leftOpen(0, 10));
  crit.max_wrist_error_mm = c.getInRange("success.max_wrist_error_mm", Range::leftOpen(0, 1e5));
  crit.max_time_to_center_s = c.getInRange("success.max_time_to_center_s", kDuration);
  crit.max_recenter_time_s = c.getInRange("success.max_recenter_time_s", kDuration);
  crit.max_feature_err = c.getInRange("success.max_feature_err", Range::leftOpen(0, 10));
  crit.max_base_height_error_m = c.getInRange("success.max_base_height_error_m", Range::leftOpen(0, 10));
  crit.max_tilt_deg = c.getInRange("success.max_tilt_deg", Range::leftOpen(0, 180));
  crit.settle_s = c.getInRange("success.settle_s", kTime);
  crit.min_lift_m = c.getInRange("success.min_lift_m", Range::leftOpen(0, kFar));
  crit.hold_s = c.getInRange("success.hold_s", kDuration);
  sim.fall_min_height_m = c.getInRange("fall.min_base_height_m", Range::closed(0, 10));
  sim.fall_max_tilt_deg = c.getInRange("fall.max_tilt_deg", Range::leftOpen(0, 180));
  sim.pushes = parsePushes(c);
  loadPeople(c, sim);
  return s;
}

}  // namespace sag::app
