// The base of the SAG nodes (sag_*_nodes.cpp, registered by sag_nodes.cpp): SagAction (a step that names its
// phase and keeps its start time) and ServoedWalk (the wrist servoing while the Shelbow point moves and the base
// walks). Internal to src/robot/behavior/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/math.h"
#include "robot/behavior/sag_motion.h"
#include "robot/behavior/sag_nodes.h"
#include "robot/navigation/navigator.h"

namespace sag::behavior {

// Each file's nodes (sag_condition_nodes.cpp, sag_search_nodes.cpp, sag_approach_nodes.cpp, sag_grasp_nodes.cpp).
void registerConditionNodes(Factory& f, SagContext* ctx);
void registerSearchNodes(Factory& f, SagContext* ctx);
void registerApproachNodes(Factory& f, SagContext* ctx);
void registerGraspNodes(Factory& f, SagContext* ctx);

inline constexpr const char* kSearch = "Search";
inline constexpr const char* kApproach = "Approach";
inline constexpr const char* kGrasp = "Grasp";

// A SAG step: a StatefulActionNode that names its phase and keeps the time it started.
class SagAction : public StatefulActionNode {
 public:
  SagAction(const std::string& name, const NodeConfig& config, SagContext* ctx, const char* phase)
      : StatefulActionNode(name, config), c_(*ctx), phase_(phase) {}

 protected:
  virtual Status start() { return run(); }
  virtual Status run() = 0;
  double elapsed() const { return c_.t - t0_; }
  // Holds the base still (velocities zero, height and pitch kept).
  void still() {
    c_.refs.base.vx = c_.refs.base.vy = c_.refs.base.yaw_rate = 0;
  }
  void arm(const ArmPoseRef& r, arm::ArmGains gains = arm::ArmGains::Stiff) {
    const arm::GripperCommand g = c_.refs.arm.gripper;
    c_.refs.arm = cartesianReference(r, g);
    c_.refs.arm.gains = gains;
    c_.refs.visual_servo = false;
  }
  SagContext& c_;

 private:
  Status onStart() final {
    t0_ = c_.t;
    c_.phase = phase_;
    return start();
  }
  Status onRunning() final {
    c_.phase = phase_;
    return run();
  }
  void onHalted() final { still(); }
  const char* phase_;
  double t0_ = 0;
};

// Shared by the Approach's nodes and WalkIntoReach: the wrist servoes (eq. 8-10) while the Shelbow moves its point
// (rate-limited) to a target, and the base heading follows the end-effector's.
class ServoedWalk : public SagAction {
 public:
  using SagAction::SagAction;

 protected:
  // from_reference: the Shelbow reference goes on from where the previous step left it (a step of the same
  // walk); otherwise it starts where the wrist is.
  void beginServo(bool from_reference) {
    double timeout = 60;
    getInput("timeout_s", timeout);
    timeout_s_ = timeout;
    t_prev_ = -1;  // the first dt() of a (re)started walk is 0
    wrist_ = from_reference ? c_.refs.arm.wrist_pos_hf : c_.measuredArmPose().wrist_hf;
    c_.refs.trot = true;
    c_.refs.visual_servo = true;
    c_.refs.arm.gains = arm::ArmGains::Nominal;  // the paper's Approach gains (Sec. V-A)
    c_.refs.arm.wrist_mode = arm::WristMode::Joint;
  }
  // The Shelbow reference moves towards `target` at most max_speed.
  void wristTowards(const Eigen::Vector3d& target, double dt, double max_speed) {
    const Eigen::Vector3d d = target - wrist_;
    const double step = max_speed * dt;
    const Eigen::Vector3d move = d.norm() > step ? Eigen::Vector3d(d.normalized() * step) : d;
    wrist_ += move;
    c_.refs.arm.wrist_pos_hf = wrist_;
    c_.refs.arm.wrist_vel_hf = dt > 0 ? Eigen::Vector3d(move / dt) : Eigen::Vector3d::Zero();
  }
  bool timedOut(const char* what) {
    if (elapsed() <= timeout_s_) return false;
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), "%s: not done within %.0f s", what, timeout_s_);
    c_.events->push(c_.t, "timeout", c_.stats.failure);
    still();
    return true;
  }
  double dt() {
    const double d = t_prev_ >= 0 ? c_.t - t_prev_ : 0.0;
    t_prev_ = c_.t;
    return d;
  }
  Eigen::Vector3d wrist_ = Eigen::Vector3d::Zero();
  double timeout_s_ = 60, t_prev_ = -1;
};

// One step along the navigator's last path into the base's references (FollowPath, WalkToVantage): towards its
// look-ahead point, the heading towards look_at_world within sag.path.view_offset_deg of the walk's direction, or
// along the walk when look_at_world is not finite.
inline void walkPathStep(SagContext& c, const Eigen::Vector3d& look_at_world) {
  const Eigen::Vector2d base = c.model->basePosition().head<2>();
  const Eigen::Vector2d ahead = navigation::lookAhead(c.nav->path(), base, c.p.path_lookahead_m);
  const Eigen::Vector2d ahead_hf = c.model->toHorizontal(Eigen::Vector3d(ahead.x(), ahead.y(), 0)).head<2>();
  const bool look = look_at_world.allFinite();
  PathWalkParams w;
  w.speed_mps = c.p.approach_speed_mps;
  w.max_vy_mps = c.p.path_max_vy_mps;
  w.max_view_offset_rad = look ? c.p.path_view_offset_rad : 0.0;
  w.heading_gain = c.p.heading_gain;
  w.max_yaw_rate = c.p.turn_rate_radps;
  const PathWalkCommand cmd =
      pathWalkCommand(w, ahead_hf, look ? Eigen::Vector2d(c.model->toHorizontal(look_at_world).head<2>()) : ahead_hf);
  c.refs.base.vx = cmd.vx;
  c.refs.base.vy = cmd.vy;
  c.refs.base.yaw_rate = cmd.yaw_rate;
}

}  // namespace sag::behavior
