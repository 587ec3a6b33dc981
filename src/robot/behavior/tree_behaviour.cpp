#include "robot/behavior/tree_behaviour.h"

#include <algorithm>
#include <cstdio>

#include "robot/behavior/sag_nodes.h"
#include "common/config.h"

namespace sag::behavior {

namespace {
Tree loadTree(Factory& f, SagContext* ctx, const TreeParams& p) {
  registerSagNodes(f, ctx);
  return f.createTreeFromFile(p.file, p.main_tree);
}
}  // namespace

void registerSagNodesForTools(Factory& f) {
  static SagContext unused;  // the nodes are built, never ticked
  registerSagNodes(f, &unused);
}

namespace {
// The first node whose port reads or writes `e`, for the error.
std::string userOf(const Tree& t, const Entry* e, const std::string& source) {
  for (const auto& n : t.nodes()) {
    for (const PortBinding& b : n->config().ports) {
      if (b.entry == e) {
        return source + ":" + std::to_string(n->config().line) + ": node '" + n->name() + "' (" +
               n->registrationID() + "): port '" + b.name + "'";
      }
    }
  }
  return source;  // not reached: only a port gives an entry of the main tree a type
}

template <class T>
void setTuning(Tree& t, const char* key, const T& v, const std::string& source) {
  Blackboard& bb = t.blackboard();
  const Entry* e = bb.entry(key);
  constexpr PortType type = portTypeOf<T>();
  if (e && e->type != PortType::Untyped && e->type != type && !(type == PortType::Int && e->type == PortType::Double)) {
    throw InputError(userOf(t, e, source) + " makes {" + key + "} " + typeName(e->type) + ", but the scenario's sag." +
                     key + " sets it as " + typeName(type));
  }
  bb.set<T>(key, v);
}
}  // namespace

void setSagTunings(Tree& t, const SagParams& p, const std::string& source) {
  // Tunings the XML may remap ({key}); the YAML keys of sag.* set them.
  setTuning<double>(t, "stop_depth_m", p.stop_depth_m, source);
  setTuning<double>(t, "lost_after_s", p.lost_after_s, source);
  setTuning<double>(t, "confirm_frames", p.confirm_frames, source);
  setTuning<int>(t, "attempts", p.attempts, source);
}

TreeBehaviour::TreeBehaviour(const TreeParams& p, const arm::ArmReference& home,
                             const locomotion::BaseCommand& base0, EventQueue& events, navigation::Navigator* nav)
    : p_(p), factory_(), tree_(loadTree(factory_, &ctx_, p)) {
  ctx_.p = p.sag;  // the nodes read it only when ticked
  ctx_.events = &events;
  ctx_.nav = nav;
  ctx_.home = home;
  ctx_.refs.arm = home;
  ctx_.refs.base = base0;
  ctx_.refs.base.vx = ctx_.refs.base.vy = ctx_.refs.base.yaw_rate = 0;
  setSagTunings(tree_, p.sag, p.file);
  tree_.setObserver([this](const TreeNode& n, Status from, Status to) {
    ctx_.events->pushTransition(ctx_.t, n.fullPath().c_str(), toString(from), toString(to));
    if (to == Status::Failure && n.children().empty()) noteLeafFailure(n);
  });
  out_ = ctx_.refs;
}

void TreeBehaviour::noteLeafFailure(const TreeNode& n) {
  // A failure climbs from one leaf to the root within a tick: the last leaf to fail is the one that ended the
  // tree. A node's own account (a timeout, a placement it could not reach) is taken with it, then cleared, so
  // that it never explains a later failure of another node.
  last_failed_ = &n;
  std::snprintf(failed_detail_, sizeof(failed_detail_), "%s", ctx_.stats.failure);
  ctx_.stats.failure[0] = '\0';
}

const char* TreeBehaviour::failure() const {
  if (status_ != Status::Failure) return "";
  if (!last_failed_) return "the behaviour tree failed";
  const TreeNode* parent = nullptr;
  for (const auto& node : tree_.nodes()) {
    const auto& c = node->children();
    if (std::find(c.begin(), c.end(), last_failed_) != c.end()) parent = node.get();
  }
  std::snprintf(failure_, sizeof(failure_), "%s failed (%s%s%s)%s%s", last_failed_->registrationID().c_str(),
                last_failed_->fullPath().c_str(), parent ? " in " : "", parent ? parent->name().c_str() : "",
                failed_detail_[0] ? ": " : "", failed_detail_);
  return failure_;
}

const References& TreeBehaviour::tick(const RobotModel& model, const RobotState& st, const vision::PerceptionOut& p,
                                      double t) {
  ctx_.model = &model;
  ctx_.state = &st;
  ctx_.perception = &p;
  ctx_.t = t;
  if (!finished() && t + 1e-9 >= next_tick_) {
    status_ = tree_.tickOnce(t);
    next_tick_ += 1.0 / p_.tick_rate_hz;
    t_tick_ = t;
    out_ = ctx_.refs;
    if (finished()) {
      ctx_.events->push(t, "behaviour_end", status_ == Status::Success ? "SUCCESS" : failure());
      out_.base.vx = out_.base.vy = out_.base.yaw_rate = 0;
      out_.arm.wrist_vel_hf.setZero();
      out_.arm.ee_vel_hf.setZero();
      ctx_.refs = out_;
    }
    return out_;
  }
  // Between tree ticks: the arm's references move on along their velocities (first-order hold).
  const double dt = t - t_tick_;
  out_.arm.wrist_pos_hf = ctx_.refs.arm.wrist_pos_hf + dt * ctx_.refs.arm.wrist_vel_hf;
  out_.arm.ee_pos_hf = ctx_.refs.arm.ee_pos_hf + dt * ctx_.refs.arm.ee_vel_hf;
  return out_;
}

}  // namespace sag::behavior
