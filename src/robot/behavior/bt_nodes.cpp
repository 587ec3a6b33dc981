// The node kinds (TreeNode, SyncActionNode, ..., DecoratorNode) and the built-in nodes, each following its
// BehaviorTree.CPP v4 source (named above each class); the table of what they do is at the top of bt.h.
// As in BT.CPP, a control or decorator is RUNNING while it ticks its children (setStatus first), so the
// observer sees a parent start before its children.
//
// Wake-ups: BT.CPP's Tree gives every node a wake-up signal, so SequenceWithMemory, RetryUntilSuccessful and
// Repeat hand the flow back to the tree (RUNNING + wake-up) when a child finished within its first tick, and
// Tree::tickOnce ticks the root again at once; tickExactlyOnce does not.
#include <algorithm>
#include <stdexcept>

#include "robot/behavior/bt.h"

namespace sag::behavior {

// ---- Node kinds (BT.CPP tree_node.cpp, action_node.cpp, control_node.cpp, decorator_node.cpp) -------------

void TreeNode::setStatus(Status s) {
  if (s == status_) return;
  const Status prev = status_;
  status_ = s;
  if (config_.context && config_.context->observer) config_.context->observer(*this, prev, s);
}

Status TreeNode::executeTick() {
  const Status s = tick();
  if (s == Status::Idle) throw std::logic_error("node '" + fullPath() + "': tick() returned IDLE");
  setStatus(s);
  return s;
}

void TreeNode::haltNode() {
  if (status_ == Status::Running) halt();
  resetStatus();
}

void TreeNode::resetStatus() { setStatus(Status::Idle); }

const PortBinding* TreeNode::findPort(std::string_view port) const {
  const auto& ports = config_.ports;
  const auto it = std::lower_bound(ports.begin(), ports.end(), port, [](const PortBinding& b, std::string_view p) {
    return std::string_view(b.name) < p;
  });
  return it != ports.end() && it->name == port ? &*it : nullptr;
}

Status SyncActionNode::executeTick() {
  const Status s = TreeNode::executeTick();
  if (s == Status::Running)
    throw std::logic_error("node '" + fullPath() + "': a SyncActionNode must not return RUNNING");
  return s;
}

Status ConditionNode::executeTick() {
  const Status s = TreeNode::executeTick();
  if (s == Status::Running)
    throw std::logic_error("node '" + fullPath() + "': a ConditionNode must not return RUNNING");
  return s;
}

Status StatefulActionNode::tick() {
  if (status() == Status::Idle) return onStart();
  if (status() == Status::Running) return onRunning();
  return status();  // finished and not reset yet: as BT.CPP, report it again
}

void ControlNode::haltChild(size_t i) { children_[i]->haltNode(); }

void ControlNode::haltChildren(size_t first) {
  for (size_t i = first; i < children_.size(); ++i) haltChild(i);
}

Status DecoratorNode::executeTick() {
  const Status s = TreeNode::executeTick();
  if (child_ && completed(child_->status())) child_->resetStatus();
  return s;
}

void DecoratorNode::resetChild() {
  if (child_) child_->haltNode();
}

// ---- Built-in nodes -------------------------------------------------------------------------------------

namespace {

// sequence_node.cpp (memory = false) and sequence_with_memory_node.cpp (memory = true).
class Sequence : public ControlNode {
 public:
  Sequence(const std::string& n, const NodeConfig& c, bool memory) : ControlNode(n, c), memory_(memory) {}

 protected:
  Status tick() override {
    if (status() != Status::Running) all_skipped_ = true;
    setStatus(Status::Running);
    while (idx_ < children_.size()) {
      const Status prev = children_[idx_]->status();
      const Status s = children_[idx_]->executeTick();
      if (s == Status::Running) return s;
      if (s == Status::Skipped) {  // as if it were not there
        ++idx_;
        continue;
      }
      all_skipped_ = false;
      if (s == Status::Failure) {
        if (memory_) {
          haltChildren(idx_);  // keep the place: the failed child is ticked again next time
        } else {
          resetChildren();
          idx_ = 0;
        }
        return s;
      }
      ++idx_;
      if (memory_ && prev == Status::Idle && idx_ < children_.size()) {
        wakeUp();
        return Status::Running;
      }
    }
    resetChildren();
    idx_ = 0;
    return all_skipped_ ? Status::Skipped : Status::Success;
  }
  void halt() override {
    if (!memory_) idx_ = 0;  // SequenceWithMemory keeps its place even when halted (BT.CPP)
    ControlNode::halt();
  }

 private:
  void wakeUp() { config().context->wake_up = true; }
  bool memory_;
  size_t idx_ = 0;
  bool all_skipped_ = true;  // every child so far was skipped: then so is the sequence
};

// fallback_node.cpp
class Fallback : public ControlNode {
 public:
  using ControlNode::ControlNode;

 protected:
  Status tick() override {
    if (status() != Status::Running) all_skipped_ = true;
    setStatus(Status::Running);
    while (idx_ < children_.size()) {
      const Status s = children_[idx_]->executeTick();
      if (s == Status::Running) return s;
      all_skipped_ &= s == Status::Skipped;
      if (s == Status::Success) {
        resetChildren();
        idx_ = 0;
        return s;
      }
      ++idx_;
    }
    resetChildren();
    idx_ = 0;
    return all_skipped_ ? Status::Skipped : Status::Failure;
  }
  void halt() override {
    idx_ = 0;
    ControlNode::halt();
  }

 private:
  size_t idx_ = 0;
  bool all_skipped_ = true;
};

// reactive_sequence.cpp (decide = Failure) and reactive_fallback.cpp (decide = Success): every tick starts
// from the first child; a RUNNING child halts all the others, the deciding status halts everything.
class Reactive : public ControlNode {
 public:
  Reactive(const std::string& n, const NodeConfig& c, Status decide) : ControlNode(n, c), decide_(decide) {}

 protected:
  Status tick() override {
    setStatus(Status::Running);
    size_t skipped = 0;
    for (size_t i = 0; i < children_.size(); ++i) {
      const Status s = children_[i]->executeTick();
      if (s == Status::Running) {
        for (size_t j = 0; j < children_.size(); ++j) {
          if (j != i) haltChild(j);
        }
        return s;
      }
      if (s == Status::Skipped) {  // reset, so that it is asked again next time
        haltChild(i);
        ++skipped;
        continue;
      }
      if (s == decide_) {
        resetChildren();
        return s;
      }
    }
    resetChildren();
    if (skipped == children_.size()) return Status::Skipped;
    return decide_ == Status::Failure ? Status::Success : Status::Failure;
  }

 private:
  Status decide_;
};

// parallel_node.cpp
class Parallel : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    return {InputPort<int>("success_count", -1, "number of children that need to succeed to trigger a SUCCESS"),
            InputPort<int>("failure_count", 1, "number of children that need to fail to trigger a FAILURE")};
  }
  void addChild(TreeNode* c) override {
    ControlNode::addChild(c);
    done_.push_back(false);  // sized at load: no allocation while ticking
  }

 protected:
  Status tick() override {
    const size_t n = children_.size();
    const int success_count = require<int>(*this, "success_count");
    all_ = success_count < 0;
    const size_t need_success = threshold(success_count);
    const size_t need_failure = threshold(require<int>(*this, "failure_count"));
    if (n < need_success || n < need_failure) {
      throw std::logic_error("node '" + fullPath() + "': fewer children than success_count/failure_count");
    }
    setStatus(Status::Running);
    size_t skipped = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!done_[i]) {
        const Status s = children_[i]->executeTick();
        if (completed(s)) {
          done_[i] = true;
          ++(s == Status::Success ? successes_ : failures_);
        }
        skipped += s == Status::Skipped;
      }
      // Decided as soon as possible: the remaining children are not ticked, the running ones are halted. With
      // success_count -1 (all), a skipped child counts as done.
      if (successes_ >= need_success || (all_ && successes_ + skipped >= need_success)) {
        clear();
        resetChildren();
        return Status::Success;
      }
      if (n - failures_ < need_success || failures_ == need_failure) {
        clear();
        resetChildren();
        return Status::Failure;
      }
    }
    return skipped == n ? Status::Skipped : Status::Running;
  }
  void halt() override {
    clear();
    ControlNode::halt();
  }

 private:
  size_t threshold(int count) const {  // Python-like negative counts: -1 = all
    const int n = static_cast<int>(children_.size());
    return static_cast<size_t>(count < 0 ? std::max(n + count + 1, 0) : count);
  }
  void clear() {
    std::fill(done_.begin(), done_.end(), false);
    successes_ = failures_ = 0;
  }
  std::vector<bool> done_;
  size_t successes_ = 0, failures_ = 0;
  bool all_ = false;
};

// inverter_node.cpp, force_success_node.h, force_failure_node.h, keep_running_until_failure_node.h: map the
// child's final status (RUNNING passes through).
class MapStatus : public DecoratorNode {
 public:
  MapStatus(const std::string& n, const NodeConfig& c, Status on_success, Status on_failure)
      : DecoratorNode(n, c), on_success_(on_success), on_failure_(on_failure) {}

 protected:
  Status tick() override {
    setStatus(Status::Running);
    const Status s = child_->executeTick();
    if (!completed(s)) return s;
    resetChild();
    return s == Status::Success ? on_success_ : on_failure_;
  }

 private:
  Status on_success_, on_failure_;
};

// retry_node.cpp (repeat_on = Failure, port num_attempts) and repeat_node.cpp (repeat_on = Success, port
// num_cycles): tick the child again while it ends with `repeat_on`, up to the count (-1: forever).
class Loop : public DecoratorNode {
 public:
  Loop(const std::string& n, const NodeConfig& c, Status repeat_on) : DecoratorNode(n, c), repeat_on_(repeat_on) {}

 protected:
  Status tick() override {
    const int max = require<int>(*this, repeat_on_ == Status::Failure ? "num_attempts" : "num_cycles");
    bool again = count_ < max || max == -1;
    setStatus(Status::Running);
    while (again) {
      const Status prev = child_->status();
      const Status s = child_->executeTick();
      if (s == Status::Running) return s;
      resetChild();
      if (s == Status::Skipped) return s;  // reset, so that it is asked again next time
      if (s != repeat_on_) {  // Retry: a success ends it; Repeat: a failure ends it
        count_ = 0;
        return s;
      }
      ++count_;
      again = count_ < max || max == -1;
      if (prev == Status::Idle && again) {  // a synchronous child: hand the flow back to the tree
        config().context->wake_up = true;
        return Status::Running;
      }
    }
    count_ = 0;
    return repeat_on_;  // Retry: all attempts failed; Repeat: all cycles succeeded
  }
  void halt() override {
    count_ = 0;
    DecoratorNode::halt();
  }

 private:
  Status repeat_on_;
  int count_ = 0;
};

// timeout_node.cpp, with the tree's clock instead of a timer thread: the deadline is checked when ticked.
class Timeout : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<int>("msec", "After a certain amount of time, halt() the child if it is still running.")};
  }

 protected:
  Status tick() override {
    if (!started_) {
      started_ = true;
      start_s_ = now();
      msec_ = require<int>(*this, "msec");
      setStatus(Status::Running);
    } else if (msec_ > 0 && now() - start_s_ >= msec_ * 1e-3 - 1e-9) {  // 1 ns: 0.6 - 0.1 < 0.5 in doubles
      started_ = false;
      resetChild();  // halts the running child
      return Status::Failure;
    }
    const Status s = child_->executeTick();
    if (completed(s)) {
      started_ = false;
      resetChild();
    }
    return s;
  }
  void halt() override {
    started_ = false;
    DecoratorNode::halt();
  }

 private:
  bool started_ = false;
  double start_s_ = 0.0;
  int msec_ = 0;
};

class Always : public SyncActionNode {
 public:
  Always(const std::string& n, const NodeConfig& c, Status s) : SyncActionNode(n, c), s_(s) {}

 protected:
  Status tick() override { return s_; }

 private:
  Status s_;
};

// subtree_node.cpp: the root of another <BehaviorTree>.
class SubTreeNode : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  NodeKind kind() const override { return NodeKind::SubTree; }

 protected:
  Status tick() override {
    if (status() == Status::Idle) setStatus(Status::Running);
    const Status s = child_->executeTick();
    if (completed(s)) resetChild();
    return s;
  }
};

struct RetryPorts {
  static PortsList providedPorts() {
    return {InputPort<int>("num_attempts",
                           "Execute again a failing child up to N times. Use -1 to create an infinite loop.")};
  }
};
struct RepeatPorts {
  static PortsList providedPorts() {
    return {
        InputPort<int>("num_cycles", "Repeat a successful child up to N times. Use -1 to create an infinite loop.")};
  }
};

template <class T, class... Extra>
void add(Factory& f, const std::string& id, NodeKind kind, PortsList ports, Extra... extra) {
  f.registerBuilder({id, kind, std::move(ports), true}, [=](const std::string& name, const NodeConfig& c) {
    return std::unique_ptr<TreeNode>(std::make_unique<T>(name, c, extra...));
  });
}

}  // namespace

namespace detail {

void registerBuiltinNodes(Factory& f) {
  using K = NodeKind;
  const Status S = Status::Success, F = Status::Failure, R = Status::Running;
  add<Sequence>(f, "Sequence", K::Control, {}, false);
  add<Sequence>(f, "SequenceWithMemory", K::Control, {}, true);
  add<Reactive>(f, "ReactiveSequence", K::Control, {}, F);
  add<Fallback>(f, "Fallback", K::Control, {});
  add<Reactive>(f, "ReactiveFallback", K::Control, {}, S);
  add<Parallel>(f, "Parallel", K::Control, Parallel::providedPorts());
  add<MapStatus>(f, "Inverter", K::Decorator, {}, F, S);
  add<MapStatus>(f, "ForceSuccess", K::Decorator, {}, S, S);
  add<MapStatus>(f, "ForceFailure", K::Decorator, {}, F, F);
  add<MapStatus>(f, "KeepRunningUntilFailure", K::Decorator, {}, R, F);
  add<Loop>(f, "RetryUntilSuccessful", K::Decorator, RetryPorts::providedPorts(), F);
  add<Loop>(f, "Repeat", K::Decorator, RepeatPorts::providedPorts(), S);
  add<Timeout>(f, "Timeout", K::Decorator, Timeout::providedPorts());
  add<Always>(f, "AlwaysSuccess", K::Action, {}, S);
  add<Always>(f, "AlwaysFailure", K::Action, {}, F);
}

std::unique_ptr<DecoratorNode> makeSubTreeNode(const std::string& name, const NodeConfig& c) {
  return std::make_unique<SubTreeNode>(name, c);
}

}  // namespace detail

}  // namespace sag::behavior
