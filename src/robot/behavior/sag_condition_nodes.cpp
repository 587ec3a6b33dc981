// The SAG tree's conditions on the perception and the gripper, WaitForObject, and the gait switches.
#include "robot/behavior/sag_action.h"

namespace sag::behavior {

namespace {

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
    return {InputPort<double>("lost_after_s", 1.0, "not seen for longer than this: lost [s]"),
            InputPort<double>("occluded_s", 0.0,
                              "... or, while the robot's map has an obstacle between the camera and where the object "
                              "was last seen, for longer than this [s]")};
  }

 protected:
  Status tick() override {
    double lost_after = c_.p.lost_after_s, occluded_s = 0;
    getInput("lost_after_s", lost_after);
    getInput("occluded_s", occluded_s);
    bool ok = c_.objectSeenWithin(lost_after);
    if (!ok && occluded_s > lost_after && c_.objectSeenWithin(occluded_s) && occluded()) {
      if (!occluded_) {
        ++c_.stats.occlusion_waits;
        c_.events->push(c_.t, "object_occluded", "behind an obstacle of the map: waiting");
      }
      occluded_ = ok = true;
    } else {
      occluded_ = false;
    }
    if (!ok && was_ok_) {
      ++c_.stats.object_losses;
      c_.events->push(c_.t, "object_lost_reaction");
    }
    was_ok_ = ok;
    return ok ? Status::Success : Status::Failure;
  }

 private:
  // An obstacle of the map on the horizontal line from the camera to the last sighting, short of the object's own
  // support (kSupportM).
  bool occluded() const {
    if (!c_.nav) return false;
    const Eigen::Vector2d cam = c_.model->cameraPosition().head<2>(), obj = c_.perception->object_world.head<2>();
    const double d = (obj - cam).norm();
    if (!(d > kSupportM)) return false;
    return c_.nav->blocksView(cam, cam + (obj - cam) * ((d - kSupportM) / d));
  }
  static constexpr double kSupportM = 0.4;  // [m]
  SagContext& c_;
  bool was_ok_ = false, occluded_ = false;
};

// Fails, for good, once the object has been seen lying on its side (knocked over: perception's lying_streak)
// for `frames` whole views in a row at one place; the run then ends with where it lies. Not while it is held, nor
// when the grasp can take it lying (sag.grasp.lying, and a detector that gives its axis: vision.detector=depth).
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
    if (c_.p.grasp.lying && p.object_axis_world.allFinite()) return Status::Success;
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
    if (ok && std::isnan(c_.stats.time_to_grasp_s)) {
      c_.stats.time_to_grasp_s = c_.t;
      c_.stats.grasp_opening_m = c_.state->gripper.opening_m;
    }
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

}  // namespace

void registerConditionNodes(Factory& f, SagContext* ctx) {
  f.registerNodeType<ObjectConfirmed>("ObjectConfirmed", ctx);
  f.registerNodeType<ObjectInSight>("ObjectInSight", ctx);
  f.registerNodeType<ObjectInGripper>("ObjectInGripper", ctx);
  f.registerNodeType<ObjectUpright>("ObjectUpright", ctx);
  f.registerNodeType<WaitForObject>("WaitForObject", ctx);
  f.registerNodeType<SetTrot>("StartTrot", ctx, true);
  f.registerNodeType<SetTrot>("StopTrot", ctx, false);
}

}  // namespace sag::behavior
