// The Search phase's steps (paper, Sec. III-A).
#include "robot/behavior/sag_action.h"

namespace sag::behavior {

namespace {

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

// Search, beyond the paper (issue 27): the scans found nothing, so the base walks to the place that sees most of
// the search region its map has not seen (behind a wall or a tall box; navigation/vantage.h), on a path round the
// obstacles, heading where it walks, the arm at the search home. FAILURE when no place is worth the walk or none
// can be reached (the Search then fails as before). The region is a disc about where the first walk began.
class WalkToVantage : public SagAction {
 public:
  WalkToVantage(const std::string& name, const NodeConfig& config, SagContext* ctx)
      : SagAction(name, config, ctx, kSearch) {}
  static PortsList providedPorts() { return {InputPort<double>("timeout_s", 60.0, "fail when not there by then [s]")}; }

 protected:
  Status start() override {
    navigation::Navigator* nav = c_.nav;
    if (!nav || !nav->params().enabled) return fail("Search: no map to choose where to look from");
    const Eigen::Vector2d base = c_.model->basePosition().head<2>();
    if (!origin_set_) origin_ = base, origin_set_ = true;
    if (visited_count_ < kMaxVisited) visited_[visited_count_++] = base;
    nav->beginVantages(base, origin_, visited_.data(), visited_count_);
    choosing_ = true;
    c_.refs.trot = true;
    return run();
  }
  // The candidates scored one per tick (each half a millisecond), then the best reachable of the first three.
  Status choose() {
    still();
    if (!c_.nav->stepVantages(vantages_)) return Status::Running;
    choosing_ = false;
    const Eigen::Vector2d base = c_.model->basePosition().head<2>();
    for (int k = 0; k < std::min(vantages_.count, 3); ++k) {
      if (c_.nav->plan(c_.t, base, vantages_.best[k].xy, kArriveM, true) != navigation::PlanStatus::Found) continue;
      goal_ = vantages_.best[k].xy;
      char detail[Event::kTextSize];
      std::snprintf(detail, sizeof(detail), "to (%.2f, %.2f) m, %.1f m away: %d unseen cells in view", goal_.x(),
                    goal_.y(), c_.nav->path().length_m, vantages_.best[k].unseen);
      c_.events->push(c_.t, "vantage", detail);
      ++c_.stats.vantage_walks;
      return Status::Running;
    }
    return fail("Search: nowhere left to look from (%d places worth it, none reachable)", vantages_.count);
  }
  Status run() override {
    double timeout = 60;
    getInput("timeout_s", timeout);
    if (elapsed() > timeout) return fail("Search: the walk to a vantage not done within %.0f s", timeout);
    arm(searchCirclePose(c_.p.search, 0, 0));
    c_.wrist_phi = 0;
    if (choosing_) return choose();
    const Eigen::Vector2d base = c_.model->basePosition().head<2>();
    if ((goal_ - base).norm() <= kArriveM + 0.05) {
      still();
      return Status::Success;
    }
    const navigation::PlanStatus status = c_.nav->plan(c_.t, base, goal_, kArriveM);
    if (status != navigation::PlanStatus::Found) {
      return fail("Search: no path to the vantage (%s)", navigation::toString(status));
    }
    walkPathStep(c_, Eigen::Vector3d::Constant(NAN));
    return Status::Running;
  }

 private:
  template <class... A>
  Status fail(const char* format, A... a) {
    std::snprintf(c_.stats.failure, sizeof(c_.stats.failure), format, a...);
    still();
    return Status::Failure;
  }
  static constexpr double kArriveM = 0.25;  // [m]
  static constexpr int kMaxVisited = 16;
  navigation::Vantages vantages_;
  std::array<Eigen::Vector2d, kMaxVisited> visited_{};
  int visited_count_ = 0;
  bool origin_set_ = false, choosing_ = false;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero(), goal_ = Eigen::Vector2d::Zero();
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

}  // namespace

void registerSearchNodes(Factory& f, SagContext* ctx) {
  f.registerNodeType<ArmToSearchHome>("ArmToSearchHome", ctx);
  f.registerNodeType<WristCircle>("WristCircle", ctx);
  f.registerNodeType<EndEffectorScan>("EndEffectorScan", ctx);
  f.registerNodeType<TurnBase>("TurnBase", ctx);
  f.registerNodeType<WalkToVantage>("WalkToVantage", ctx);
  f.registerNodeType<LookAtLastSeen>("LookAtLastSeen", ctx);
}

}  // namespace sag::behavior
