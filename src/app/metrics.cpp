#include "app/metrics.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"

namespace sag::app {

namespace {
// Tracking metrics skip the first seconds, while the arm settles from its initial posture.
constexpr double kArmSettleS = 1.0;
// Stiffness: the wrist displacement from its reference, averaged over the last second of a push (the spring
// has settled by then: the Shelbow dampers are near critical).
constexpr double kSteadyS = 1.0;
}  // namespace

RunMetrics::RunMetrics(const Scenario& s) : s_(s) {
  phase_s_.reserve(8);
  yaw_.reset(s.sim.base_yaw_rad);
  for (const auto& p : s.sim.pushes) {
    push_end_ = std::max(push_end_, p.start_s + p.duration_s);
    if (p.site == "wrist") wrist_pushes_.push_back({p.force, p.start_s + p.duration_s});
  }
  // A velocity kick of the trunk (faults.world.kicks) is a disturbance as a push is: recovered is measured
  // after the last of either.
  for (const auto& k : s.sim.faults.kicks) push_end_ = std::max(push_end_, k.start_s + k.window_s);
  disturbed_ = !s.sim.pushes.empty() || !s.sim.faults.kicks.empty();
}

void RunMetrics::onTick(const TickRecord& r) {
  const RobotState& st = r.state;
  const ActuatorVector& applied = r.applied;
  const double t = st.time_s;
  const Eigen::Matrix3d& R = r.R_base;
  tilt_ = r.tilt_deg;
  if (!first_) {
    max_torque_step_ = std::max(max_torque_step_, (applied - prev_).head<kNumLegJoints>().cwiseAbs().maxCoeff());
  }
  first_ = false;
  prev_ = applied;
  if (t >= s_.success.settle_s) {
    if (!z_ref_set_) {
      z_ref_ = st.base_pos.z();
      z_ref_set_ = true;
    }
    max_height_err_ = std::max(max_height_err_, std::fabs(st.base_pos.z() - z_ref_));
    max_tilt_ = std::max(max_tilt_, tilt_);
    const double z_cmd = r.robot.wbc.has_qp ? r.robot.wbc.base_ref.pos.z() : z_ref_;
    height_sq_ += (st.base_pos.z() - z_cmd) * (st.base_pos.z() - z_cmd);
    ++height_n_;
  }
  yaw_.step(headingOf(R));
  if (t_speed0_ < 0 && t >= s_.robot.behaviour.script.command_start_s + 1.0) {  // after the command's ramp
    t_speed0_ = t;
    p_speed0_ = st.base_pos;
  }
  if (disturbed_ && t >= push_end_ + 2.0) {
    tilt_after_push_ = std::max(tilt_after_push_, tilt_);
    // Back to the commanded motion: the base velocity against the trunk's reference (the rate-limited command),
    // not against zero, so that a push while walking can count as recovered.
    const Eigen::Vector2d v_cmd = r.robot.wbc.has_qp ? Eigen::Vector2d(r.robot.wbc.base_ref.vel.head<2>()) : Eigen::Vector2d::Zero();
    speed_after_push_ = std::max(speed_after_push_, (st.base_linvel_world.head<2>() - v_cmd).norm());
  }

  // Arm.
  // SAG bookkeeping (the phase names are static strings: compared by address).
  if (phase_s_.empty() || phase_s_.back().first != r.robot.phase) {
    auto it = std::find_if(phase_s_.begin(), phase_s_.end(), [&](const auto& e) { return e.first == r.robot.phase; });
    if (it == phase_s_.end()) phase_s_.emplace_back(r.robot.phase, 0.0);
    else std::rotate(it, it + 1, phase_s_.end());  // the current phase last
  }
  phase_s_.back().second += r.dt_s;
  // The lift is measured from where the object was when both pads first closed on it (a stool, a floor or a
  // person's hand); before any grasp, from its initial height.
  object_z_ = r.object_truth_world.z();
  const double pad = s_.success.pad_contact_n;
  const bool pads = r.pad_force_n[0] > pad && r.pad_force_n[1] > pad;
  // (a pad force that flickers for less than 0.1 s while holding is not a new grasp)
  if (std::isnan(object_z0_) || (pads && t - pads_last_s_ > 0.1)) object_z0_ = object_z_;
  if (pads) pads_last_s_ = t;
  const bool held = pads && object_z_ >= object_z0_ + s_.success.min_lift_m;
  if (!held) held_since_ = NAN;
  else if (std::isnan(held_since_)) held_since_ = t;
  if (r.robot.perception.new_frame && r.robot.perception.seen) last_depth_ = r.robot.perception.det.depth_m;
  const Eigen::Vector3d o_hf = rotZ(headingOf(R)).transpose() * (r.object_truth_world - st.base_pos);
  object_dist_ = o_hf.head<2>().norm();
  object_bearing_ = std::atan2(o_hf.y(), o_hf.x());

  if (s_.robot.wbc.kind == control::WholeBodyParams::Kind::Posture) return;  // no arm controller
  arm_saturated_ = r.robot.wbc.arm_saturated;
  const Eigen::Vector3d& wrist_hf = r.wrist_hf;
  const arm::ArmReference& aref = r.robot.wbc.arm_ref;
  for (auto& w : wrist_pushes_) {
    if (t >= w.end - kSteadyS && t < w.end) {
      w.ref_sum += aref.wrist_pos_hf;
      w.pos_sum += wrist_hf;
      ++w.n;
    }
  }
  if (t >= kArmSettleS) {
    const double e_w = (aref.wrist_pos_hf - wrist_hf).norm();
    wrist_sq_ += e_w * e_w;
    wrist_max_ = std::max(wrist_max_, e_w);
    const double e_e = (aref.ee_pos_hf - r.ee_hf).norm();
    ee_sq_ += e_e * e_e;
    ++arm_n_;
  }
}

void RunMetrics::onFrame(const TickRecord& r) {
  const vision::PerceptionOut& p = r.robot.perception;
  const vision::Detection& d = p.det;
  const bool window = d.stamp_s >= s_.success.vision_metrics_start_s;
  // in_view_fraction: every frame delivered from vision.metrics_start_s on, whatever the phase.
  if (window) {
    ++frames_;
    frames_seen_ += d.valid;
  }
  ++selection_[static_cast<int>(p.selection)];
  if (d.valid && std::isfinite(d.size_ratio)) {
    size_ratio_min_ = std::min(size_ratio_min_, d.size_ratio);
    size_ratio_max_ = std::max(size_ratio_max_, d.size_ratio);
  }
  if (d.valid && std::isfinite(d.extent_ratio)) extent_ratio_max_ = std::max(extent_ratio_max_, d.extent_ratio);
  if (!r.robot.wbc.servoing) return;
  if (window) {
    ++servo_frames_;
    servo_frames_seen_ += d.valid;
  }
  if (!d.valid) return;
  const double e = r.robot.wbc.feature_error.head<2>().norm();
  feature_.emplace_back(d.stamp_s, e);
  feat_last_ = e;
  if (window) {
    feat_sq_ += e * e;
    feat_max_ = std::max(feat_max_, e);
    ++feat_n_;
  }
}

void RunMetrics::baseMetrics(const Eigen::Vector3d& p_end, double t_end, bool fell, nlohmann::json& m) const {
  m["base_height_max_error_m"] = max_height_err_;
  m["base_height_rms_m"] = height_n_ ? std::sqrt(height_sq_ / height_n_) : 0.0;
  m["max_tilt_deg"] = max_tilt_;
  m["drift_m"] = (p_end - s_.sim.base_position).head<2>().norm();
  m["final_base_height_m"] = p_end.z();
  m["max_leg_torque_step_nm"] = max_torque_step_;
  m["heading_change_deg"] = (yaw_.unwrapped() - s_.sim.base_yaw_rad) * 180.0 / M_PI;
  double mean_speed = 0;
  if (t_speed0_ >= 0 && t_end > t_speed0_ + 0.5) {
    mean_speed = (rotZ(s_.sim.base_yaw_rad).transpose() * (p_end - p_speed0_)).x() / (t_end - t_speed0_);
  }
  m["mean_forward_speed"] = mean_speed;
  if (disturbed_) {
    m["recovered"] = !fell && t_end >= push_end_ + 2.5 && tilt_after_push_ < 5.0 && speed_after_push_ < 0.3;
    // the largest |v - v_cmd| from 2 s after the last push or kick
    m["speed_error_after_push_mps"] = speed_after_push_;
  }
}

// Arm: stiffness K = |F| / (displacement along F), per axis of the pushes at the wrist; the wrist's tracking.
void RunMetrics::armMetrics(nlohmann::json& m) const {
  double k_sum[3] = {0, 0, 0};
  int k_n[3] = {0, 0, 0};
  for (const auto& w : wrist_pushes_) {
    if (w.n == 0) continue;
    const Eigen::Vector3d dx = (w.pos_sum - w.ref_sum) / w.n;
    Eigen::Index axis;
    w.force.cwiseAbs().maxCoeff(&axis);
    // A displacement below 0.1 um (a stiff arm) is reported as 0.1 um: K <= |F| 1e7.
    const double along = std::max(dx.dot(w.force.normalized()), 1e-7);
    k_sum[axis] += w.force.norm() / along;
    ++k_n[axis];
  }
  const char* names[3] = {"x", "y", "z"};
  double err = 0;
  bool any = false;
  for (int a = 0; a < 3; ++a) {
    if (k_n[a] == 0) continue;
    const double k = k_sum[a] / k_n[a];
    m[std::string("stiffness_measured_") + names[a]] = k;
    err = std::max(err, std::fabs(k / s_.robot.wbc.arm.shelbow.kp[a] - 1.0));
    any = true;
  }
  if (any) m["stiffness_error_rel"] = err;
  if (arm_n_ > 0) {
    m["wrist_rms_mm"] = 1e3 * std::sqrt(wrist_sq_ / arm_n_);
    m["wrist_max_mm"] = 1e3 * wrist_max_;
    m["ee_rms_mm"] = 1e3 * std::sqrt(ee_sq_ / arm_n_);
    m["arm_torque_saturations"] = arm_saturated_;
  }
}

// Vision: convergence of |(x, y)| (normalised image coordinates) and its exponential rate.
void RunMetrics::featureMetrics(nlohmann::json& m) const {
  if (feature_.empty()) return;
  constexpr double kCentered = 0.01;
  double t_center = NAN;
  for (const auto& [t, e] : feature_) {
    if (e < kCentered) {
      t_center = t - s_.robot.behaviour.script.visual_servo_start_s;
      break;
    }
  }
  // Least-squares slope of ln|e| over the decay: from the first frame until |e| first drops below
  // 2 kCentered (past that, noise and the compliant Shelbow's motion dominate), at most 2 s.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  const double t0 = feature_.front().first;
  for (const auto& [t, e] : feature_) {
    if (t > t0 + 2.0 || e < 2 * kCentered) break;
    const double y = std::log(e);
    sx += t;
    sy += y;
    sxx += t * t;
    sxy += t * y;
    ++n;
  }
  if (n >= 3 && n * sxx - sx * sx > 1e-12) m["decay_rate_fit"] = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
  m["time_to_center_s"] = std::isfinite(t_center) ? nlohmann::json(t_center) : nlohmann::json(nullptr);
  m["feature_err_initial"] = feature_.front().second;
  m["feature_err_final"] = feat_last_;
  if (feat_n_ > 0) {
    m["feature_err_rms"] = std::sqrt(feat_sq_ / feat_n_);
    m["feature_err_max"] = feat_max_;
  }
}

// The frames: how many saw the target, and how the target selection decided.
void RunMetrics::frameMetrics(nlohmann::json& m) const {
  if (frames_ > 0) m["in_view_fraction"] = static_cast<double>(frames_seen_) / frames_;
  // The same over the frames delivered while visual servoing (the in_view check; before issue 11 this was
  // in_view_fraction).
  if (servo_frames_ > 0) m["in_view_fraction_servoing"] = static_cast<double>(servo_frames_seen_) / servo_frames_;
  using vision::TargetSelection;
  auto n = [&](TargetSelection k) { return selection_[static_cast<int>(k)]; };
  nlohmann::json ts = {{"frames_single", n(TargetSelection::Single)}, {"frames_chosen", n(TargetSelection::Chosen)},
                       {"frames_wrong_size", n(TargetSelection::WrongSize)},
                       {"frames_outside_gate", n(TargetSelection::OutsideGate)},
                       {"frames_ambiguous", n(TargetSelection::Ambiguous)},
                       {"frames_partial", n(TargetSelection::Partial)}};
  const bool sized = size_ratio_min_ <= size_ratio_max_;
  ts["size_ratio_min"] = sized ? nlohmann::json(size_ratio_min_) : nlohmann::json(nullptr);
  ts["size_ratio_max"] = sized ? nlohmann::json(size_ratio_max_) : nlohmann::json(nullptr);
  ts["extent_ratio_max"] = std::isfinite(extent_ratio_max_) ? nlohmann::json(extent_ratio_max_) : nlohmann::json(nullptr);
  m["target_selection"] = ts;
}

// The SAG: the phases' durations and where the object ended.
void RunMetrics::sagMetrics(double t_end, nlohmann::json& m) const {
  if (s_.robot.behaviour.kind != BehaviourParams::Kind::Tree) return;
  nlohmann::json ph = nlohmann::json::object();
  for (const auto& [name, sec] : phase_s_) ph[name] = sec;
  m["phase_durations_s"] = ph;
  m["final_object_height_m"] = object_z_;
  m["object_lift_m"] = object_z_ - object_z0_;
  m["held_for_s"] = std::isnan(held_since_) ? 0.0 : t_end - held_since_;
  m["final_camera_depth_m"] = std::isnan(last_depth_) ? nlohmann::json(nullptr) : nlohmann::json(last_depth_);
  m["final_object_distance_m"] = object_dist_;  // true object from the trunk origin, horizontal
  m["final_object_bearing_deg"] = object_bearing_ * 180.0 / M_PI;
}

// One success check against the metrics (Behaviour and Recentred: filled by the runner and ExperimentMetrics).
bool RunMetrics::passes(Check c, double t_end, const nlohmann::json& m) const {
  const Criteria& crit = s_.success;
  const behavior::ScriptParams& script = s_.robot.behaviour.script;
  auto number = [&](const char* key) { return m.contains(key) && m[key].is_number() ? m[key].get<double>() : NAN; };
  switch (c) {
    case Check::Height: return max_height_err_ <= crit.max_base_height_error_m;
    case Check::Tilt: return max_tilt_ <= crit.max_tilt_deg;
    case Check::Drift: return number("drift_m") <= crit.max_drift_m;
    case Check::Speed:
      return script.command.vx != 0 &&
             std::fabs(number("mean_forward_speed") / script.command.vx - 1.0) <= crit.speed_tolerance_rel;
    case Check::Heading:
      return std::fabs(number("heading_change_deg") - script.yaw_delta_rad * 180.0 / M_PI) <= crit.heading_tolerance_deg;
    case Check::Recovered: return m.contains("recovered") && m["recovered"].get<bool>();
    case Check::Stiffness: return number("stiffness_error_rel") <= crit.stiffness_tolerance_rel;
    case Check::Wrist: return arm_n_ > 0 && 1e3 * wrist_max_ <= crit.max_wrist_error_mm;
    case Check::Centred: return number("time_to_center_s") <= crit.max_time_to_center_s;
    case Check::Grasped: return !std::isnan(held_since_) && t_end - held_since_ >= crit.hold_s - 1e-6;
    case Check::InView: return servo_frames_ > 0 && servo_frames_seen_ == servo_frames_ && feat_max_ <= crit.max_feature_err;
    case Check::Behaviour:
    case Check::Recentred:
    case Check::NoCollision: return false;
  }
  return false;
}

void RunMetrics::finish(const Eigen::Vector3d& p_end, double t_end, bool fell, nlohmann::json& m,
                        nlohmann::json& checks) const {
  baseMetrics(p_end, t_end, fell, m);
  armMetrics(m);
  featureMetrics(m);
  frameMetrics(m);
  sagMetrics(t_end, m);
  for (const Check c : s_.success.checks) checks[toString(c)] = passes(c, t_end, m);
}

}  // namespace sag::app
