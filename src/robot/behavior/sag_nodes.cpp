#include "robot/behavior/sag_nodes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/math.h"

namespace sag::behavior {

namespace {

constexpr const char* kSearch = "Search";
constexpr const char* kApproach = "Approach";
constexpr const char* kGrasp = "Grasp";
// An Approach walk that begins this much nearer than stop_depth backs off to it; otherwise it only walks forward,
// as the paper's [m].
constexpr double kBackOffMargin = 0.05;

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

// ---- Conditions -------------------------------------------------------------------------------------------

class ObjectConfirmed : public ConditionNode {
 public:
  ObjectConfirmed(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ConditionNode(name, config), c_(*ctx) {}
  static PortsList providedPorts() {
    return {InputPort<double>("frames", 3.0, "consecutive frames with the object seen")};
  }

 protected:
  Status tick() override {
    double frames = c_.p.confirm_frames;
    getInput("frames", frames);
    const bool ok = c_.perception->seen_streak >= frames;
    if (ok && std::isnan(c_.stats.time_to_detect_s)) {
      c_.stats.time_to_detect_s = c_.t;
      c_.events->push(c_.t, "object_detected");
    }
    return ok ? Status::Success : Status::Failure;
  }

 private:
  SagContext& c_;
};

class ObjectInSight : public ConditionNode {
 public:
  ObjectInSight(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ConditionNode(name, config), c_(*ctx) {}
  static PortsList providedPorts() {
    return {InputPort<double>("lost_after_s", 1.0, "not seen for longer than this: lost [s]")};
  }

 protected:
  Status tick() override {
    double lost_after = c_.p.lost_after_s;
    getInput("lost_after_s", lost_after);
    const bool ok = c_.objectSeenWithin(lost_after);
    if (!ok && was_ok_) {
      ++c_.stats.object_losses;
      c_.events->push(c_.t, "object_lost_reaction");
    }
    was_ok_ = ok;
    return ok ? Status::Success : Status::Failure;
  }

 private:
  SagContext& c_;
  bool was_ok_ = false;
};

// Fails, for good, once the object has been seen lying on its side (knocked over: perception's lying_streak)
// for `frames` whole views in a row at one place; the run then ends with where it lies. Not while it is held.
class ObjectUpright : public ConditionNode {
 public:
  ObjectUpright(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ConditionNode(name, config), c_(*ctx) {}
  static PortsList providedPorts() {
    return {InputPort<double>("frames", 10.0, "whole views lying in a row that make the object knocked over")};
  }

 protected:
  Status tick() override {
    if (down_) return Status::Failure;
    double frames = 10;
    getInput("frames", frames);
    const vision::PerceptionOut& p = *c_.perception;
    if (p.lying_streak < frames || c_.objectGripped()) return Status::Success;
    down_ = true;
    const Eigen::Vector3d& at = p.lying_at;
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), "the object lies on its side at (%.2f, %.2f, %.2f) m",
                  at.x(), at.y(), at.z());
    c_.events->push(c_.t, "object_knocked_over", c_.stats.failure);
    return Status::Failure;
  }

 private:
  SagContext& c_;
  bool down_ = false;
};

class ObjectInGripper : public ConditionNode {
 public:
  ObjectInGripper(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ConditionNode(name, config), c_(*ctx) {}

 protected:
  Status tick() override {
    const bool ok = c_.objectGripped();
    if (ok && std::isnan(c_.stats.time_to_grasp_s)) c_.stats.time_to_grasp_s = c_.t;
    return ok ? Status::Success : Status::Failure;
  }

 private:
  SagContext& c_;
};

// RUNNING until a detection is confirmed (SUCCESS) or timeout_s passed (FAILURE): a phase that starts on its
// own waits for the first frames.
class WaitForObject : public StatefulActionNode {
 public:
  WaitForObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : StatefulActionNode(name, config), c_(*ctx) {}
  static PortsList providedPorts() { return {InputPort<double>("timeout_s", 3.0, "[s]")}; }

 protected:
  Status onStart() override {
    t0_ = c_.t;
    return onRunning();
  }
  Status onRunning() override {
    double timeout = 3;
    getInput("timeout_s", timeout);
    if (c_.perception->seen_streak >= c_.p.confirm_frames) return Status::Success;
    return c_.t - t0_ > timeout ? Status::Failure : Status::Running;
  }
  void onHalted() override {}

 private:
  SagContext& c_;
  double t0_ = 0;
};

// ---- Gait -------------------------------------------------------------------------------------------------

class SetTrot : public SyncActionNode {
 public:
  SetTrot(const std::string& name, const NodeConfig& config, SagContext* ctx, bool on)
      : SyncActionNode(name, config), c_(*ctx), on_(on) {}

 protected:
  Status tick() override {
    c_.refs.trot = on_;
    if (!on_) c_.refs.base.vx = c_.refs.base.vy = c_.refs.base.yaw_rate = 0;
    return Status::Success;
  }

 private:
  SagContext& c_;
  bool on_;
};

// ---- Search (Sec. III-A) ----------------------------------------------------------------------------------

// The arm to the search home: the wrist on the circle in front, the tool pointing forward (min-jerk).
class ArmToSearchHome : public SagAction {
 public:
  ArmToSearchHome(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}

 protected:
  Status start() override {
    from_ = c_.measuredArmPose();
    c_.refs.arm.gripper = arm::GripperCommand::Open;
    return run();
  }
  Status run() override {
    const ArmPose to = searchCirclePose(c_.p.search, 0, 0).pose;
    arm(blendPoses(from_, to, elapsed(), c_.p.arm_move_s));
    c_.wrist_phi = 0;
    return elapsed() >= c_.p.arm_move_s ? Status::Success : Status::Running;
  }

 private:
  ArmPose from_;
};

// The wrist point along the circle about the arm base (eq. 6) to A, B or the front, the tool pointing outward.
class WristCircle : public SagAction {
 public:
  WristCircle(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}
  static PortsList providedPorts() { return {InputPort<std::string>("to", "A, B or front")}; }

 protected:
  Status start() override {
    std::string to;
    getInput("to", to);
    if (to == "A") {
      target_ = searchLimitAngle(c_.p.search, SearchSide::Left);
      c_.side = SearchSide::Left;
    } else if (to == "B") {
      target_ = searchLimitAngle(c_.p.search, SearchSide::Right);
      c_.side = SearchSide::Right;
    } else {
      target_ = 0;
    }
    phi0_ = c_.wrist_phi;
    return run();
  }
  Status run() override {
    const double rate = c_.p.search.wrist_rate_rad_s;
    const double T = std::fabs(target_ - phi0_) / rate;
    const double s = T > 0 ? std::min(elapsed() / T, 1.0) : 1.0;
    c_.wrist_phi = phi0_ + s * (target_ - phi0_);
    const double phi_dot = s < 1.0 ? std::copysign(rate, target_ - phi0_) : 0.0;
    arm(searchCirclePose(c_.p.search, c_.wrist_phi, phi_dot));
    return s >= 1.0 ? Status::Success : Status::Running;
  }

 private:
  double target_ = 0, phi0_ = 0;
};

// At A or B: the end-effector scans backward on a circle about the wrist (eq. 7), roll and pitch fixed,
// and comes back to pointing outward.
class EndEffectorScan : public SagAction {
 public:
  EndEffectorScan(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}
  static PortsList providedPorts() { return {InputPort<std::string>("side", "A (left) or B (right)")}; }

 protected:
  Status start() override {
    std::string side;
    getInput("side", side);
    side_ = side == "B" ? SearchSide::Right : SearchSide::Left;
    c_.side = side_;
    return run();
  }
  Status run() override {
    const double D = backwardScanDuration(c_.p.search, side_);
    const double u = elapsed() / D;  // 0..1 out, 1..2 back
    const bool back = u > 1.0;
    ArmPoseRef r = backwardScan(c_.p.search, side_, back ? std::max(2.0 - u, 0.0) : u);
    if (back) {
      r.wrist_vel_hf = -r.wrist_vel_hf;
      r.ee_vel_hf = -r.ee_vel_hf;
    }
    if (u >= 2.0) {
      r.wrist_vel_hf.setZero();
      r.ee_vel_hf.setZero();
    }
    arm(r);
    return u >= 2.0 ? Status::Success : Status::Running;
  }

 private:
  SearchSide side_ = SearchSide::Left;
};

// The base turns in place by angle_deg (trotting), the arm at the search home.
class TurnBase : public SagAction {
 public:
  TurnBase(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}
  static PortsList providedPorts() { return {InputPort<double>("angle_deg", 180.0, "heading change [deg]")}; }

 protected:
  Status start() override {
    double deg = 180;
    getInput("angle_deg", deg);
    remaining_ = deg * M_PI / 180.0;
    yaw_.reset(c_.model->heading());
    ++c_.stats.search_turns;
    c_.refs.trot = true;
    return run();
  }
  Status run() override {
    remaining_ -= yaw_.step(c_.model->heading());
    arm(searchCirclePose(c_.p.search, 0, 0));
    c_.wrist_phi = 0;
    const double r = c_.p.turn_rate_radps;
    c_.refs.base.yaw_rate = std::clamp(c_.p.heading_gain * remaining_, -r, r);
    if (std::fabs(remaining_) < 0.05) {
      c_.refs.base.yaw_rate = 0;
      return Status::Success;
    }
    return Status::Running;
  }

 private:
  double remaining_ = 0;
  AngleUnwrapper yaw_;
};

// Local search: the camera to the direction the object was last seen in, then a sweep about it.
// FAILURE when never seen, or when the sweep ends without the object (the tree then runs the full Search).
class LookAtLastSeen : public SagAction {
 public:
  LookAtLastSeen(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}
  static PortsList providedPorts() { return {InputPort<double>("sweep_deg", 30.0, "sweep either side [deg]")}; }

 protected:
  Status start() override {
    if (!c_.perception->everSeen()) return Status::Failure;
    double deg = 30;
    getInput("sweep_deg", deg);
    sweep_ = deg * M_PI / 180.0;
    const Eigen::Vector3d o = c_.objectHf();
    const SearchParams& sp = c_.p.search;
    const Eigen::Vector2d d = (o - sp.arm_base_hf).head<2>();
    psi_ = std::atan2(d.y(), d.x());
    const double lim_a = searchLimitAngle(sp, SearchSide::Left), lim_b = searchLimitAngle(sp, SearchSide::Right);
    c_.wrist_phi = std::clamp(psi_, lim_b, lim_a);
    c_.side = psi_ >= 0 ? SearchSide::Left : SearchSide::Right;
    const Eigen::Vector3d w = searchWristPoint(sp, c_.wrist_phi);
    pitch_ = std::atan2(w.z() - o.z(), std::max((o - w).head<2>().norm(), 0.2));
    from_ = c_.measuredArmPose();
    return run();
  }
  Status run() override {
    const double move = c_.p.arm_move_s, rate = c_.p.search.ee_scan_rate_rad_s;
    const double t = elapsed();
    double yaw = psi_;
    if (t > move) {  // out to +sweep, over to -sweep, back to the middle
      const double a = (t - move) * rate;
      yaw += a < sweep_ ? a : a < 3 * sweep_ ? 2 * sweep_ - a : a < 4 * sweep_ ? a - 4 * sweep_ : 0.0;
    }
    ArmPose to;
    to.wrist_hf = searchWristPoint(c_.p.search, c_.wrist_phi);
    to.ee_rot_hf = toolRotation(yaw, pitch_);
    to.ee_hf = to.wrist_hf + c_.p.search.ee_radius_m * to.ee_rot_hf.col(2);
    if (t < move) {
      arm(blendPoses(from_, to, t, move));
    } else {
      arm(ArmPoseRef{to, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    }
    return t >= move + 4 * sweep_ / rate ? Status::Failure : Status::Running;
  }

 private:
  ArmPose from_;
  double psi_ = 0, pitch_ = 0, sweep_ = 0.5;
};

// ---- Approach (Sec. III-B) and the servoed walk of Grasp --------------------------------------------------

// Shared by ApproachObject and WalkIntoReach: the wrist servoes (eq. 8-10) while the Shelbow moves its point
// (rate-limited) to a target, and the base heading follows the end-effector's.
class ServoedWalk : public SagAction {
 public:
  using SagAction::SagAction;

 protected:
  void beginServo() {
    double timeout = 60;
    getInput("timeout_s", timeout);
    timeout_s_ = timeout;
    t_prev_ = -1;  // the first dt() of a (re)started walk is 0: the Shelbow reference starts where the wrist is
    wrist_ = c_.measuredArmPose().wrist_hf;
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

// Align, then walk (Sec. III-B): the wrist to the crossing of the search circle with the base-object line (A or
// B on the excluded arc), then the base turning until it faces the object (the wrist point following that
// crossing as it moves to the front), then the Shelbow reference held and the base walking until the camera
// depth reads stop_depth_m. The heading follows the end-effector's, which points at the object: the bearing of
// the object's last 3-D sighting is used (the same direction while the object is centred, and steadier).
class ApproachObject : public ServoedWalk {
 public:
  ApproachObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kApproach) {}
  static PortsList providedPorts() {
    return {InputPort<double>("stop_depth_m", 0.7, "stop at this camera depth [m]"),
            InputPort<double>("timeout_s", 60.0, "fail when not there by then [s]")};
  }

 protected:
  Status start() override {
    stage_ = Stage::Wrist;
    walking_ = back_ = false;
    beginServo();
    return run();
  }
  Status run() override {
    if (timedOut("Approach")) return Status::Failure;
    const double step = dt();
    double stop_depth = c_.p.stop_depth_m;
    getInput("stop_depth_m", stop_depth);
    const Eigen::Vector3d o = c_.objectHf();
    const double err = headingError(o);
    const double r = c_.p.turn_rate_radps;
    const double turn = std::clamp(c_.p.heading_gain * err, -r, r);
    switch (stage_) {
      case Stage::Wrist:  // the wrist to the crossing, the base still
        target_ = approachWristTarget(c_.p.search, o, c_.side).pos_hf;
        wristTowards(target_, step, c_.p.wrist_speed_mps);
        still();
        if ((wrist_ - target_).norm() < 0.01) stage_ = Stage::Turn;
        return Status::Running;
      case Stage::Turn:  // the base turns; the crossing moves to the front with it
        target_ = approachWristTarget(c_.p.search, o, c_.side).pos_hf;
        wristTowards(target_, step, c_.p.wrist_speed_mps);
        c_.refs.base.vx = 0;
        c_.refs.base.yaw_rate = turn;
        if (std::fabs(err) < c_.p.aligned_rad) stage_ = Stage::Walk;
        return Status::Running;
      case Stage::Walk:
        break;
    }
    wristTowards(target_, step, c_.p.wrist_speed_mps);  // ends at the last target and is held there
    c_.refs.base.yaw_rate = turn;
    const vision::PerceptionOut& p = *c_.perception;
    if (!p.seen) {  // between sightings: wait (ObjectInSight decides when it is lost)
      c_.refs.base.vx = 0;
      return Status::Running;
    }
    // Forward to stop_depth, or back to it when the walk starts nearer (an object beside the robot: the wrist's
    // crossing brings the camera within a few decimetres of it, too close to see it whole), slowly: the camera
    // backs away from an object under it, which the servo must follow.
    const double remaining = p.det.depth_m - stop_depth;
    if (!walking_) back_ = remaining < -kBackOffMargin;
    walking_ = true;
    c_.refs.base.vx = back_ ? std::clamp(c_.p.approach_gain * remaining, -c_.p.back_off_speed_mps, 0.0)
                            : std::clamp(c_.p.approach_gain * remaining, 0.0, c_.p.approach_speed_mps);
    if (back_ ? remaining >= -0.02 : remaining <= 0.02) {
      c_.refs.base.vx = 0;
      return Status::Success;
    }
    return Status::Running;
  }

 private:
  enum class Stage { Wrist, Turn, Walk } stage_ = Stage::Wrist;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  bool walking_ = false, back_ = false;  // the walk has begun; it backs off (it began nearer than stop_depth)
};

// Grasp, first part: the wrist held at the object's height (plus wrist_above_object_m, see docs/deviations.md)
// with its longitudinal distance reduced, the wrist still servoing, the base walking until the object is
// walk_stop_m ahead of the trunk.
class WalkIntoReach : public ServoedWalk {
 public:
  WalkIntoReach(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() {
    return {InputPort<double>("timeout_s", 40.0, "fail when not there by then [s]")};
  }

 protected:
  Status start() override {
    beginServo();
    target_ = wrist_;
    target_.x() -= c_.p.wrist_pull_back_m;
    return run();
  }
  Status run() override {
    if (timedOut("Grasp walk")) return Status::Failure;
    const double step = dt();
    const Eigen::Vector3d o = c_.objectHf();
    target_.z() = std::clamp(o.z() + c_.p.wrist_above_object_m, c_.p.search.arm_base_hf.z() + 0.15,
                             c_.p.search.wrist_height_m + 0.25);
    wristTowards(target_, step, c_.p.wrist_speed_mps);
    c_.refs.base.yaw_rate = std::clamp(c_.p.heading_gain * headingError(o), -c_.p.turn_rate_radps,
                                       c_.p.turn_rate_radps);
    // Forward only: after the Approach's 0.7 m of camera depth the object is usually nearer than walk_stop_m
    // already, and GraspObject places the base itself.
    const double ahead = o.head<2>().norm();
    c_.refs.base.vx = std::clamp(c_.p.approach_gain * (ahead - c_.p.walk_stop_m), 0.0, c_.p.grasp_speed_mps);
    if (ahead <= c_.p.walk_stop_m + 0.01) {
      c_.refs.base.vx = 0;
      return Status::Success;
    }
    return Status::Running;
  }

 private:
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
};

// ---- Grasp (Sec. III-C), open loop ------------------------------------------------------------------------

// The grasp position is computed, then the base makes its last adjustments and the arm grasps open loop
// (servoing off: the camera is too close). Steps: (1) trotting in place, still servoing, the object's 3-D
// position averaged over estimate_s; (2) servo off, the arm up and back, the base walks (state estimate only)
// until the object is grasp_distance_m ahead and centred; (3) four feet down, the pitch of eq. 11;
// (4) pre-grasp, grasp pose, gripper closed.
class GraspObject : public SagAction {
 public:
  GraspObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}

 protected:
  Status start() override {
    ++c_.stats.grasp_attempts;
    still();
    c_.refs.trot = true;
    c_.refs.arm.gripper = arm::GripperCommand::Open;
    sum_.setZero();
    n_ = 0;
    last_stamp_ = c_.perception->stamp_s;
    stage_ = Stage::Estimate;
    return run();
  }
  Status run() override {
    const SagParams& p = c_.p;
    const double t = elapsed();
    switch (stage_) {
      case Stage::Estimate: {
        // Only whole views: the box of a blob cut by the border or by a nearer surface is off its object's
        // centre, and the grasp has the gripper's +-1 cm of clearance about the bottle.
        // Each frame once: the tree ticks at its own rate, so a frame is new when its stamp is.
        const vision::PerceptionOut& po = *c_.perception;
        if (po.stamp_s > last_stamp_ && po.seen && !po.det.at_border && !po.det.occluded) {
          sum_ += po.object_world;
          ++n_;
        }
        last_stamp_ = po.stamp_s;
        if (t < p.estimate_s) return Status::Running;
        object_world_ = n_ > 0 ? Eigen::Vector3d(sum_ / n_) : po.object_world;
        // While the base walks: the arm up and back, the tool already pointing down.
        up_ = carryPose(p.grasp, liftPose(p.grasp, graspPose(p.grasp, c_.model->toHorizontal(object_world_))));
        from_ = c_.measuredArmPose();
        t_stage_ = t;
        stage_ = Stage::Place;
        [[fallthrough]];
      }
      case Stage::Place: {
        arm(blendPoses(from_, up_, t - t_stage_, p.place_move_s));
        const Eigen::Vector3d o = c_.model->toHorizontal(object_world_);
        const double ex = o.x() - p.grasp_distance_m, ey = o.y();
        const double v = p.grasp_speed_mps;
        c_.refs.base.vx = std::clamp(p.approach_gain * ex, -v, v);
        c_.refs.base.vy = std::clamp(p.approach_gain * ey, -v, v);
        c_.refs.base.yaw_rate = std::clamp(p.heading_gain * std::atan2(ey, std::max(o.x(), 0.3)),
                                           -p.turn_rate_radps, p.turn_rate_radps);
        const bool placed = std::fabs(ex) < 0.02 && std::fabs(ey) < 0.02 && t - t_stage_ > p.place_move_s;
        if (!placed) {
          if (t - t_stage_ > p.place_timeout_s) {
            std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), "Grasp: the base did not reach the object");
            still();
            return Status::Failure;
          }
          return Status::Running;
        }
        still();
        c_.refs.trot = false;  // the gait stops at its next four-feet window
        t_stage_ = t;
        stage_ = Stage::Settle;
        return Status::Running;
      }
      case Stage::Settle:
        if (t - t_stage_ < p.settle_s) return Status::Running;
        {  // eq. 11 on the grasp point, in the trunk frame of now
          grasp_ = graspPose(p.grasp, c_.model->toHorizontal(object_world_));
          const Eigen::Vector3d g_base = c_.model->baseRotation().transpose() *
                                         (c_.model->horizontalRotation() * grasp_.ee_hf);
          c_.refs.base.pitch = basePitchCommand(graspBasePitch(g_base, p.grasp.shoulder_hf));
        }
        t_stage_ = t;
        stage_ = Stage::Lean;
        return Status::Running;
      case Stage::Lean:
        if (t - t_stage_ < p.lean_s) return Status::Running;
        grasp_ = graspPose(p.grasp, c_.model->toHorizontal(object_world_));  // where the base stands now
        pre_ = preGraspPose(p.grasp, grasp_);
        from_ = c_.measuredArmPose();
        t_stage_ = t;
        stage_ = Stage::Reach;
        return Status::Running;
      case Stage::Reach: {
        const double u = t - t_stage_, T = p.arm_move_s, D = p.descend_s;
        if (u < T + 0.5) {
          arm(blendPoses(from_, pre_, u, T));
        } else if (u < T + D + 1.0) {
          arm(blendPoses(pre_, grasp_, u - T - 0.5, D));
        } else {
          c_.refs.arm.gripper = arm::GripperCommand::Close;
        }
        return u >= T + D + 1.0 + p.close_s ? Status::Success : Status::Running;
      }
    }
    return Status::Failure;
  }

 private:
  enum class Stage { Estimate, Place, Settle, Lean, Reach } stage_ = Stage::Estimate;
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero(), object_world_ = Eigen::Vector3d::Zero();
  int n_ = 0;
  double t_stage_ = 0, last_stamp_ = 0;
  ArmPose from_, up_, pre_, grasp_;
};

// Lift, the trunk back level, then the arm to its carry posture, gripper closed.
class LiftObject : public SagAction {
 public:
  LiftObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}

 protected:
  Status start() override {
    from_ = c_.measuredArmPose();
    lift_ = liftPose(c_.p.grasp, from_);
    carry_ = carryPose(c_.p.grasp, lift_);
    return run();
  }
  Status run() override {
    const double t = elapsed(), T = c_.p.arm_move_s;
    c_.refs.arm.gripper = arm::GripperCommand::Close;
    if (t < T) {
      arm(blendPoses(from_, lift_, t, T));
    } else {
      c_.refs.base.pitch = 0;  // "the base adjusts its pitch"
      arm(blendPoses(lift_, carry_, t - T, T));
    }
    return t >= 2 * T + 0.5 ? Status::Success : Status::Running;
  }

 private:
  ArmPose from_, lift_, carry_;
};

// A grasp on nothing, or a grip lost while lifting or holding: open, back along the tool axis, the trunk level,
// a step back. The event (port `event`) says which.
class ReleaseAndBackOff : public SagAction {
 public:
  ReleaseAndBackOff(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() {
    return {InputPort<std::string>("event", "grasp_missed", "the event logged: grasp_missed or grip_lost")};
  }

 protected:
  Status start() override {
    c_.refs.arm.gripper = arm::GripperCommand::Open;
    from_ = c_.measuredArmPose();
    to_ = preGraspPose(c_.p.grasp, from_);
    std::string event = "grasp_missed";  // short: no allocation
    getInput("event", event);
    c_.events->push(c_.t, event.c_str());
    return run();
  }
  Status run() override {
    const double t = elapsed(), T = c_.p.arm_move_s;
    arm(blendPoses(from_, to_, t, T));
    c_.refs.base.pitch = 0;
    if (t > T) {
      c_.refs.trot = true;
      c_.refs.base.vx = t < T + 2.5 ? -0.15 : 0.0;
    }
    return t >= T + 4.0 ? Status::Success : Status::Running;
  }

 private:
  ArmPose from_, to_;
};

// Holds everything as it is for duration_s.
class HoldObject : public SagAction {
 public:
  HoldObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() { return {InputPort<double>("duration_s", 2.0, "[s]")}; }

 protected:
  Status run() override {
    double d = 2;
    getInput("duration_s", d);
    return elapsed() >= d ? Status::Success : Status::Running;
  }
};

}  // namespace

void registerSagNodes(Factory& f, SagContext* ctx) {
  f.registerNodeType<ObjectConfirmed>("ObjectConfirmed", ctx);
  f.registerNodeType<ObjectInSight>("ObjectInSight", ctx);
  f.registerNodeType<ObjectInGripper>("ObjectInGripper", ctx);
  f.registerNodeType<ObjectUpright>("ObjectUpright", ctx);
  f.registerNodeType<WaitForObject>("WaitForObject", ctx);
  f.registerNodeType<SetTrot>("StartTrot", ctx, true);
  f.registerNodeType<SetTrot>("StopTrot", ctx, false);
  f.registerNodeType<ArmToSearchHome>("ArmToSearchHome", ctx);
  f.registerNodeType<WristCircle>("WristCircle", ctx);
  f.registerNodeType<EndEffectorScan>("EndEffectorScan", ctx);
  f.registerNodeType<TurnBase>("TurnBase", ctx);
  f.registerNodeType<LookAtLastSeen>("LookAtLastSeen", ctx);
  f.registerNodeType<ApproachObject>("ApproachObject", ctx);
  f.registerNodeType<WalkIntoReach>("WalkIntoReach", ctx);
  f.registerNodeType<GraspObject>("GraspObject", ctx);
  f.registerNodeType<LiftObject>("LiftObject", ctx);
  f.registerNodeType<ReleaseAndBackOff>("ReleaseAndBackOff", ctx);
  f.registerNodeType<HoldObject>("HoldObject", ctx);
}

}  // namespace sag::behavior
