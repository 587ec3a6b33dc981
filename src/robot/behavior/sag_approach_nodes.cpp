// The Approach phase's steps (paper, Sec. III-B) and the servoed walk that opens the Grasp.
#include "robot/behavior/sag_action.h"

namespace sag::behavior {

namespace {

// An Approach walk that begins this much nearer than stop_depth backs off to it; otherwise it only walks forward,
// as the paper's [m].
constexpr double kBackOffMargin = 0.05;

// Approach, step 1: the wrist to the crossing of the search circle with the base-object line (A or B on the
// excluded arc), the base still.
class WristToCrossing : public ServoedWalk {
 public:
  WristToCrossing(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kApproach) {}
  static PortsList providedPorts() { return {InputPort<double>("timeout_s", 60.0, "fail when not there by then [s]")}; }

 protected:
  Status start() override {
    beginServo(false);
    return run();
  }
  Status run() override {
    if (timedOut("Approach (the wrist to the crossing)")) return Status::Failure;
    const double step = dt();
    const Eigen::Vector3d target = approachWristTarget(c_.p.search, c_.objectHf(), c_.side).pos_hf;
    wristTowards(target, step, c_.p.wrist_speed_mps);
    still();
    return (wrist_ - target).norm() < 0.01 ? Status::Success : Status::Running;
  }
};

// Approach, step 2: the base turns until it faces the object; the crossing moves to the front with it. The
// heading follows the end-effector's, which points at the object: the bearing of the object's last 3-D sighting
// is used (the same direction while the object is centred, and steadier).
class TurnToObject : public ServoedWalk {
 public:
  TurnToObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kApproach) {}
  static PortsList providedPorts() {
    return {InputPort<double>("timeout_s", 60.0, "fail when not facing the object by then [s]"),
            OutputPort<Eigen::Vector3d>("crossing", "the wrist point the walk holds, horizontal frame [m]")};
  }

 protected:
  Status start() override {
    beginServo(true);
    return run();
  }
  Status run() override {
    if (timedOut("Approach (the turn to the object)")) return Status::Failure;
    const double step = dt();
    const Eigen::Vector3d o = c_.objectHf();
    const double err = headingError(o), r = c_.p.turn_rate_radps;
    target_ = approachWristTarget(c_.p.search, o, c_.side).pos_hf;
    wristTowards(target_, step, c_.p.wrist_speed_mps);
    c_.refs.base.vx = 0;
    c_.refs.base.yaw_rate = std::clamp(c_.p.heading_gain * err, -r, r);
    if (std::fabs(err) >= c_.p.aligned_rad) return Status::Running;
    setOutput("crossing", target_);
    return Status::Success;
  }

 private:
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
};

// Approach, beyond the paper (issue 27): round what stands between the base and the object. The robot's map
// (navigation/navigator.h) gives a path to a free place within the stand-off of the object; the base walks it
// (pathWalkCommand) while the wrist servoes on the object, replanning a few times a second, until the straight
// line on to the stand-off is clear: from there WalkToObject walks straight at the object as the paper's does.
// With the line clear from the start (an open floor, the paper's scene) it ends at once. The object may be hidden
// by what the path goes round: the walk goes on towards where it was last seen for lost_s. No path: failure, with
// the planner's reason.
class FollowPath : public ServoedWalk {
 public:
  FollowPath(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kApproach) {}
  static PortsList providedPorts() {
    return {InputPort<double>("timeout_s", 90.0, "fail when not past the obstacles by then [s]"),
            InputPort<double>("lost_s", 8.0, "fail when the object is not seen for this long [s]")};
  }

 protected:
  Status start() override {
    beginServo(true);
    walked_ = false;
    return run();
  }
  Status run() override {
    navigation::Navigator* nav = c_.nav;
    if (!nav || !nav->params().enabled) return done();
    if (timedOut("Approach (the path round obstacles)")) return Status::Failure;
    const double step = dt();
    double lost_s = 8.0;
    getInput("lost_s", lost_s);
    if (!c_.objectSeenWithin(lost_s)) {
      return fail("object_lost_on_path", "Approach: the object not seen for %.0f s on the path", lost_s);
    }
    const Eigen::Vector2d base = c_.model->basePosition().head<2>(), goal = c_.perception->object_world.head<2>();
    const Eigen::Vector2d to = goal - base;
    const double standoff = nav->params().planner.goal_tolerance_m;
    if (to.norm() <= standoff + 0.05) return done();
    const navigation::PlanStatus status = nav->plan(c_.t, base, goal);
    if (nav->lineClear(base, goal - to * (standoff / to.norm()))) return done();
    if (status != navigation::PlanStatus::Found) {
      return fail("no_path", "Approach: no path to the object (%s)", navigation::toString(status));
    }
    const Eigen::Vector3d o = c_.objectHf();
    wristTowards(approachWristTarget(c_.p.search, o, c_.side).pos_hf, step, c_.p.wrist_speed_mps);
    walkPathStep(c_, c_.perception->object_world);
    if (!walked_) {
      ++c_.stats.path_walks;
      c_.stats.path_planned_m += nav->path().length_m;
      char detail[Event::kTextSize];
      std::snprintf(detail, sizeof(detail), "%.1f m through %d points", nav->path().length_m, nav->path().count);
      c_.events->push(c_.t, "path_walk", detail);
    }
    walked_ = true;
    return Status::Running;
  }

 private:
  Status done() {
    still();
    if (walked_) c_.events->push(c_.t, "path_clear", "the way on to the object is clear");
    return Status::Success;
  }
  template <class... A>
  Status fail(const char* event, const char* format, A... a) {
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), format, a...);
    c_.events->push(c_.t, event, c_.stats.failure);
    still();
    return Status::Failure;
  }
  bool walked_ = false;
};

// Approach, step 3: the Shelbow point held at the crossing, the base walks until the camera depth reads
// stop_depth_m, the heading still following the object.
class WalkToObject : public ServoedWalk {
 public:
  WalkToObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : ServoedWalk(name, config, ctx, kApproach) {}
  static PortsList providedPorts() {
    return {InputPort<double>("stop_depth_m", 0.7, "stop at this camera depth [m]"),
            InputPort<double>("timeout_s", 60.0, "fail when not there by then [s]"),
            InputPort<Eigen::Vector3d>("crossing", "the wrist point held, horizontal frame [m] (TurnToObject's)")};
  }

 protected:
  Status start() override {
    walking_ = back_ = false;
    beginServo(true);
    target_ = wrist_;
    getInput("crossing", target_);
    return run();
  }
  Status run() override {
    if (timedOut("Approach")) return Status::Failure;
    const double step = dt();
    double stop_depth = c_.p.stop_depth_m;
    getInput("stop_depth_m", stop_depth);
    const double r = c_.p.turn_rate_radps;
    wristTowards(target_, step, c_.p.wrist_speed_mps);  // ends at the crossing and is held there
    c_.refs.base.yaw_rate = std::clamp(c_.p.heading_gain * headingError(c_.objectHf()), -r, r);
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
    beginServo(false);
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

}  // namespace

void registerApproachNodes(Factory& f, SagContext* ctx) {
  f.registerNodeType<WristToCrossing>("WristToCrossing", ctx);
  f.registerNodeType<TurnToObject>("TurnToObject", ctx);
  f.registerNodeType<FollowPath>("FollowPath", ctx);
  f.registerNodeType<WalkToObject>("WalkToObject", ctx);
  f.registerNodeType<WalkIntoReach>("WalkIntoReach", ctx);
}

}  // namespace sag::behavior
