// The Grasp phase's steps after the servoed walk (paper, Sec. III-C), the lift, the release and the hold.
#include "robot/behavior/grasp_clearance.h"
#include "robot/behavior/sag_action.h"

namespace sag::behavior {

namespace {

// The grasp runs open loop from the object's 3-D position (servoing off: the camera is too close). The steps
// hand the position on through the blackboard: EstimateObject writes {object} (world), LeanTrunk {object_hf}
// (the horizontal frame of where the base stands after the lean), which the reach and the descent use.
bool objectInput(TreeNode& n, SagContext& c, const char* port, Eigen::Vector3d& out) {
  if (n.getInput(port, out) && out.allFinite()) return true;
  std::snprintf(c.stats.failure, sizeof(c.stats.failure), "%s: no object position on port '%s'",
                n.registrationID().c_str(), port);
  return false;
}

// A lying object's axis (world) in the horizontal frame of now; NaN (upright) when the port is unset or NaN.
Eigen::Vector3d axisInput(TreeNode& n, SagContext& c, const char* port) {
  Eigen::Vector3d a = Eigen::Vector3d::Constant(NAN);
  if (!n.getInput(port, a) || !a.allFinite()) return Eigen::Vector3d::Constant(NAN);
  return c.model->horizontalRotation().transpose() * a;
}

// Grasp, step 1: trotting in place, still servoing, the object's 3-D position averaged over estimate_s.
class EstimateObject : public SagAction {
 public:
  EstimateObject(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() {
    return {OutputPort<Eigen::Vector3d>("object", "the object's position averaged over whole views, world [m]"),
            OutputPort<Eigen::Vector3d>("axis", "a lying object's axis averaged over them, world (NaN: upright)")};
  }

 protected:
  Status start() override {
    ++c_.stats.grasp_attempts;
    still();
    c_.refs.trot = true;
    c_.refs.arm.gripper = arm::GripperCommand::Open;
    sum_.setZero();
    axis2_.setZero();
    n_ = 0;
    last_stamp_ = c_.perception->stamp_s;
    return run();
  }
  Status run() override {
    // Only whole views: the box of a blob cut by the border or by a nearer surface is off its object's centre,
    // and the grasp has the gripper's +-1 cm of clearance about the bottle. Each frame once: the tree ticks at
    // its own rate, so a frame is new when its stamp is.
    const vision::PerceptionOut& po = *c_.perception;
    if (po.stamp_s > last_stamp_ && po.seen && !po.det.at_border && !po.det.occluded) {
      sum_ += po.object_world;
      ++n_;
      const double a = std::atan2(po.object_axis_world.y(), po.object_axis_world.x());
      if (po.object_axis_world.allFinite()) axis2_ += Eigen::Vector2d(std::cos(2 * a), std::sin(2 * a));  // +-axis
    }
    last_stamp_ = po.stamp_s;
    if (elapsed() < c_.p.estimate_s) return Status::Running;
    setOutput("object", n_ > 0 ? Eigen::Vector3d(sum_ / n_) : po.object_world);
    // Lying: seen so (perception's lying streak) by a detector that knows the axis, and grasped so (sag.grasp.lying).
    const bool lying = c_.p.grasp.lying && po.lying_streak > 0 && axis2_.norm() > 0;
    const double a = 0.5 * std::atan2(axis2_.y(), axis2_.x());
    if (lying) {
      ++c_.stats.lying_grasps;
      char text[Event::kTextSize];
      std::snprintf(text, sizeof(text), "lying, its axis at %.0f deg (world): grasped across it", a * 180 / M_PI);
      c_.events->push(c_.t, "grasp_lying", text);
    }
    setOutput("axis", lying ? Eigen::Vector3d(std::cos(a), std::sin(a), 0) : Eigen::Vector3d::Constant(NAN));
    return Status::Success;
  }

 private:
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d axis2_ = Eigen::Vector2d::Zero();  // the axis' doubled angle summed: a and -a are one axis
  int n_ = 0;
  double last_stamp_ = 0;
};

// Grasp, step 2: servo off, the arm up and back (the tool already pointing down), the base walks on its state
// estimate until the object is grasp_distance_m ahead and centred.
class PlaceBase : public SagAction {
 public:
  PlaceBase(const std::string& name, const NodeConfig& config, SagContext* ctx) : SagAction(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() { return {InputPort<Eigen::Vector3d>("object", "world [m]")}; }

 protected:
  Status start() override {
    if (!objectInput(*this, c_, "object", object_)) return Status::Failure;
    const GraspParams& g = c_.p.grasp;
    up_ = carryPose(g, liftPose(g, graspPose(g, c_.model->toHorizontal(object_))));
    from_ = c_.measuredArmPose();
    return run();
  }
  Status run() override {
    const SagParams& p = c_.p;
    const double t = elapsed();
    arm(blendPoses(from_, up_, t, p.place_move_s));
    const Eigen::Vector3d o = c_.model->toHorizontal(object_);
    const double ex = o.x() - p.grasp_distance_m, ey = o.y(), v = p.grasp_speed_mps;
    c_.refs.base.vx = std::clamp(p.approach_gain * ex, -v, v);
    c_.refs.base.vy = std::clamp(p.approach_gain * ey, -v, v);
    c_.refs.base.yaw_rate = std::clamp(p.heading_gain * std::atan2(ey, std::max(o.x(), 0.3)), -p.turn_rate_radps,
                                       p.turn_rate_radps);
    if (std::fabs(ex) < 0.02 && std::fabs(ey) < 0.02 && t > p.place_move_s) {
      still();
      return Status::Success;
    }
    if (t <= p.place_timeout_s) return Status::Running;
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), "Grasp: the base did not reach the object");
    still();
    return Status::Failure;
  }

 private:
  Eigen::Vector3d object_ = Eigen::Vector3d::Zero();
  ArmPose from_, up_;
};

// Grasp, step 4 (after StopTrot): the four feet down, the base still, for settle_s.
class Settle : public SagAction {
 public:
  Settle(const std::string& name, const NodeConfig& config, SagContext* ctx) : SagAction(name, config, ctx, kGrasp) {}

 protected:
  Status run() override { return elapsed() >= c_.p.settle_s ? Status::Success : Status::Running; }
};

// Grasp, step 5: the trunk pitched by eq. 11 on the grasp point (in the trunk frame of now), for lean_s; then
// the object in the horizontal frame of where the base stands.
class LeanTrunk : public SagAction {
 public:
  LeanTrunk(const std::string& name, const NodeConfig& config, SagContext* ctx) : SagAction(name, config, ctx, kGrasp) {}
  static PortsList providedPorts() {
    return {InputPort<Eigen::Vector3d>("object", "world [m]"),
            InputPort<Eigen::Vector3d>("axis", "a lying object's axis, world (NaN or unset: upright)"),
            OutputPort<Eigen::Vector3d>("object_hf", "the object after the lean, horizontal frame [m]")};
  }

 protected:
  Status start() override {
    if (!objectInput(*this, c_, "object", object_)) return Status::Failure;
    const GraspParams& g = c_.p.grasp;
    const ArmPose grasp = graspPose(g, c_.model->toHorizontal(object_), axisInput(*this, c_, "axis"));
    const Eigen::Vector3d g_base = c_.model->baseRotation().transpose() * (c_.model->horizontalRotation() * grasp.ee_hf);
    c_.refs.base.pitch = basePitchCommand(graspBasePitch(g_base, g.shoulder_hf));  // eq. 11
    return run();
  }
  Status run() override {
    if (elapsed() < c_.p.lean_s) return Status::Running;
    setOutput("object_hf", c_.model->toHorizontal(object_));
    return Status::Success;
  }

 private:
  Eigen::Vector3d object_ = Eigen::Vector3d::Zero();
};

// Grasp, steps 6 and 7: the arm to the pre-grasp pose above the object (min-jerk over arm_move_s), or from there
// down to the grasp pose (descend_s); each then held 0.5 s.
class ArmToGraspPose : public SagAction {
 public:
  ArmToGraspPose(const std::string& name, const NodeConfig& config, SagContext* ctx, bool descend)
      : SagAction(name, config, ctx, kGrasp), descend_(descend) {}
  static PortsList providedPorts() {
    return {InputPort<Eigen::Vector3d>("object_hf", "horizontal frame [m]"),
            InputPort<Eigen::Vector3d>("axis", "a lying object's axis, world (NaN or unset: upright)"),
            BidirectionalPort<double>("yaw", "the grasp's yaw, HF: the reach chooses it clear of the objects beside "
                                             "the target, the descent keeps it [rad]")};
  }

 protected:
  Status start() override {
    Eigen::Vector3d o_hf;
    if (!objectInput(*this, c_, "object_hf", o_hf)) return Status::Failure;
    const Eigen::Vector3d axis = axisInput(*this, c_, "axis");
    double yaw = NAN;
    if (!descend_ || !getInput("yaw", yaw) || !std::isfinite(yaw)) yaw = chooseYaw(o_hf, axis);
    to_ = graspPose(c_.p.grasp, o_hf, axis, yaw);
    if (descend_ && !wayDownClear(to_)) return Status::Failure;
    if (!descend_) setOutput("yaw", yaw);
    from_ = preGraspPose(c_.p.grasp, to_);
    if (!descend_) {
      to_ = from_;
      from_ = c_.measuredArmPose();
    }
    return run();
  }
  Status run() override {
    const double T = descend_ ? c_.p.descend_s : c_.p.arm_move_s;
    arm(blendPoses(from_, to_, elapsed(), T));
    return elapsed() >= T + 0.5 ? Status::Success : Status::Running;
  }

 private:
  // The objects seen beside the target, HF of now.
  int nearbyHf(std::array<vision::NearbyObject, vision::NearbyObjects::kCapacity>& out) const {
    const vision::NearbyObjects& n = c_.perception->nearby;
    for (int i = 0; i < n.count; ++i) {
      const vision::NearbyObject& o = n.obj[static_cast<size_t>(i)];
      vision::NearbyObject& h = out[static_cast<size_t>(i)];
      h = o;
      h.centre = c_.model->toHorizontal(o.centre);
      h.top_m = o.top_m - o.centre.z() + h.centre.z();
    }
    return n.count;
  }
  double chooseYaw(const Eigen::Vector3d& o_hf, const Eigen::Vector3d& axis_hf) const {
    if (axis_hf.allFinite()) return NAN;  // lying: graspPose takes the axis' yaw
    std::array<vision::NearbyObject, vision::NearbyObjects::kCapacity> objects;
    const int n = nearbyHf(objects);
    const ArmPose g = graspPose(c_.p.grasp, o_hf);
    double clearance = 0;
    return clearGraspYaw(c_.p.grasp.fingers, g.ee_hf, approachYaw(c_.p.grasp, o_hf), objects.data(), n, clearance);
  }
  // Before the descent: the fingers' way down clear of the objects beside the target (their latest sighting).
  bool wayDownClear(const ArmPose& g) {
    std::array<vision::NearbyObject, vision::NearbyObjects::kCapacity> objects;
    const int n = nearbyHf(objects);
    const Eigen::Vector3d x = g.ee_rot_hf.col(0);
    const double clearance =
        fingerClearance(c_.p.grasp.fingers, g.ee_hf, std::atan2(-x.x(), x.y()), objects.data(), n);
    if (clearance >= 0) return true;
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure),
                  "the fingers' way down is blocked: an object %.0f mm into their path", -1000 * clearance);
    c_.events->push(c_.t, "grasp_blocked", c_.stats.failure);
    return false;
  }

  bool descend_;
  ArmPose from_, to_;
};

// Grasp, step 8: the gripper closes, for close_s.
class CloseGripper : public SagAction {
 public:
  CloseGripper(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kGrasp) {}

 protected:
  Status run() override {
    c_.refs.arm.gripper = arm::GripperCommand::Close;
    return elapsed() >= c_.p.close_s ? Status::Success : Status::Running;
  }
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

void registerGraspNodes(Factory& f, SagContext* ctx) {
  f.registerNodeType<EstimateObject>("EstimateObject", ctx);
  f.registerNodeType<PlaceBase>("PlaceBase", ctx);
  f.registerNodeType<Settle>("Settle", ctx);
  f.registerNodeType<LeanTrunk>("LeanTrunk", ctx);
  f.registerNodeType<ArmToGraspPose>("ReachPreGrasp", ctx, false);
  f.registerNodeType<ArmToGraspPose>("DescendToGrasp", ctx, true);
  f.registerNodeType<CloseGripper>("CloseGripper", ctx);
  f.registerNodeType<LiftObject>("LiftObject", ctx);
  f.registerNodeType<ReleaseAndBackOff>("ReleaseAndBackOff", ctx);
  f.registerNodeType<HoldObject>("HoldObject", ctx);
}

}  // namespace sag::behavior
