// The rest of BehaviorTree.CPP v4's built-in nodes, each after its BT.CPP source (named above each class):
//   IfThenElse(2-3 children)   not reactive: the first child's SUCCESS runs the second, its FAILURE the third
//                              (or FAILURE with two); then that branch's status
//   WhileDoElse(2-3 children)  reactive: the condition every tick, halting the other branch when it changes
//   Switch2..Switch6           port `variable` against case_1..case_N; the matching child, the last (default)
//                              otherwise; a running child of another case is halted
//   Sleep(msec)                RUNNING for msec of the tree's time, then SUCCESS
//   Delay(delay_msec)          RUNNING for delay_msec, then ticks its child
//   RunOnce(then_skip=true)    ticks its child until it completes once; then SKIPPED (or that status again)
//   SetBlackboard(value, output_key)  writes a literal or another entry into output_key; SUCCESS
// Timers use the tree's (simulated) clock, as Timeout does: a timer ends when the node is ticked after it.
#include <stdexcept>

#include "robot/behavior/bt.h"

namespace sag::behavior {

namespace {

void needChildren(const TreeNode& n, size_t lo, size_t hi) {
  const size_t k = n.children().size();
  if (k < lo || k > hi) {
    throw std::logic_error("node '" + n.fullPath() + "' (" + n.registrationID() + ") must have " +
                           std::to_string(lo) + (lo == hi ? "" : " or " + std::to_string(hi)) + " children");
  }
}

// if_then_else_node.cpp
class IfThenElse : public ControlNode {
 public:
  using ControlNode::ControlNode;

 protected:
  Status tick() override {
    needChildren(*this, 2, 3);
    setStatus(Status::Running);
    if (idx_ == 0) {
      const Status c = children_[0]->executeTick();
      if (c == Status::Running) return c;
      if (c == Status::Success) {
        idx_ = 1;
      } else if (c == Status::Failure) {
        if (children_.size() == 3) {
          idx_ = 2;
        } else {
          resetChildren();
          return c;
        }
      } else {  // a skipped condition: as BT.CPP, a logic error
        throw std::logic_error("node '" + fullPath() + "': the condition of IfThenElse returned SKIPPED");
      }
    }
    const Status s = children_[idx_]->executeTick();
    if (s == Status::Running) return s;
    resetChildren();
    idx_ = 0;
    return s;
  }
  void halt() override {
    idx_ = 0;
    ControlNode::halt();
  }

 private:
  size_t idx_ = 0;
};

// while_do_else_node.cpp
class WhileDoElse : public ControlNode {
 public:
  using ControlNode::ControlNode;

 protected:
  Status tick() override {
    needChildren(*this, 2, 3);
    setStatus(Status::Running);
    const Status c = children_[0]->executeTick();
    if (c == Status::Running) return c;
    Status s = Status::Failure;
    if (c == Status::Success) {
      if (children_.size() == 3) haltChild(2);
      s = children_[1]->executeTick();
    } else if (c == Status::Failure) {
      if (children_.size() == 3) {
        haltChild(1);
        s = children_[2]->executeTick();
      }
    } else {
      throw std::logic_error("node '" + fullPath() + "': the condition of WhileDoElse returned SKIPPED");
    }
    if (s == Status::Running) return s;
    resetChildren();
    return s;
  }
};

// The binding of a node's port (the loader sorted them by name; a handful per node).
const PortBinding& portOf(const TreeNode& n, std::string_view name) {
  for (const PortBinding& b : n.config().ports) {
    if (b.name == name) return b;
  }
  throw std::logic_error("node '" + n.fullPath() + "': no port '" + std::string(name) + "'");
}

// Whether an entry's value equals `text` read as a value of the entry's type (no allocation but for strings).
bool equals(const Entry& e, std::string_view text) {
  if (const auto* s = std::get_if<std::string>(&e.value)) return *s == text;
  if (std::holds_alternative<std::monostate>(e.value)) return false;
  const auto v = parseLiteral(static_cast<PortType>(e.value.index()), text);
  return v && *v == e.value;
}

// switch_node.h: N cases and a default (the last child). `variable` is any entry (or a literal), compared with
// each case's text read as a value of its type.
template <int N>
class Switch : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    PortsList p{AnyPort(PortDirection::Input, "variable", "the value compared with each case")};
    for (int i = 1; i <= N; ++i) p.insert(InputPort<std::string>("case_" + std::to_string(i), ""));
    return p;
  }

 protected:
  Status tick() override {
    needChildren(*this, N + 1, N + 1);
    const PortBinding& var = portOf(*this, "variable");
    int match = N;  // the default
    for (int i = 0; i < N && match == N; ++i) {
      const PortBinding& c = portOf(*this, kCase[i]);
      const std::string* text = std::get_if<std::string>(&c.literal);
      if (c.entry) text = std::get_if<std::string>(&c.entry->value);
      if (!text) continue;
      if (var.entry ? equals(*var.entry, *text) : var.text == *text) match = i;
    }
    if (running_ >= 0 && running_ != match) haltChild(running_);
    setStatus(Status::Running);
    const Status s = children_[match]->executeTick();
    if (s == Status::Running) {
      running_ = match;
    } else {
      resetChildren();
      running_ = -1;
    }
    return s;
  }
  void halt() override {
    running_ = -1;
    ControlNode::halt();
  }

 private:
  static constexpr const char* kCase[6] = {"case_1", "case_2", "case_3", "case_4", "case_5", "case_6"};
  int running_ = -1;
};

// sleep_node.cpp
class Sleep : public StatefulActionNode {
 public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() { return {InputPort<int>("msec", "time to sleep [ms] (the tree's clock)")}; }

 protected:
  Status onStart() override {
    const int msec = require<int>(*this, "msec");
    if (msec <= 0) return Status::Success;
    end_s_ = now() + msec * 1e-3;
    return Status::Running;
  }
  Status onRunning() override { return now() >= end_s_ - 1e-9 ? Status::Success : Status::Running; }
  void onHalted() override {}

 private:
  double end_s_ = 0;
};

// delay_node.cpp
class Delay : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<int>("delay_msec", "tick the child after this many ms (the tree's clock)")};
  }

 protected:
  Status tick() override {
    if (!started_) {
      const int msec = require<int>(*this, "delay_msec");
      started_ = true;
      end_s_ = now() + msec * 1e-3;
      setStatus(Status::Running);
    }
    if (now() < end_s_ - 1e-9) return Status::Running;
    const Status s = child_->executeTick();
    if (s != Status::Running) {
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
  double end_s_ = 0;
};

// run_once_node.h
class RunOnce : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<bool>("then_skip", true, "after the child completed: SKIPPED (true) or its status again")};
  }

 protected:
  Status tick() override {
    bool skip = true;
    getInput("then_skip", skip);
    if (done_) return skip ? Status::Skipped : returned_;
    setStatus(Status::Running);
    const Status s = child_->executeTick();
    if (completed(s)) {
      done_ = true;
      returned_ = s;
      resetChild();
    }
    return s;
  }

 private:
  bool done_ = false;
  Status returned_ = Status::Idle;
};

// set_blackboard_node.h: value is a literal or a {key}; output_key names the entry written ("key" or "{key}",
// created at load). A literal is read as a value of the entry's type (an untyped entry takes it as text); an
// entry is copied with its type (int into double). FAILURE when the value does not fit the entry.
class SetBlackboard : public SyncActionNode {
 public:
  SetBlackboard(const std::string& name, const NodeConfig& c) : SyncActionNode(name, c) {
    const PortBinding& out = portOf(*this, "output_key");
    dst_ = out.entry ? out.entry : c.blackboard->getOrCreate(detail::trim(out.text)).get();
  }
  static PortsList providedPorts() {
    return {AnyPort(PortDirection::Input, "value", "the literal, or {key} of the entry, to copy"),
            AnyPort(PortDirection::InOut, "output_key", "the blackboard entry written")};
  }

 protected:
  Status tick() override {
    const PortBinding& value = portOf(*this, "value");
    if (value.entry) return copy(value.entry->value) ? Status::Success : Status::Failure;
    if (dst_->type == PortType::Untyped) dst_->type = PortType::String;
    const auto v = parseLiteral(dst_->type, value.text);
    return v && copy(*v) ? Status::Success : Status::Failure;
  }

 private:
  bool copy(const PortValue& v) {
    if (std::holds_alternative<std::monostate>(v)) return false;
    const auto type = static_cast<PortType>(v.index());
    if (dst_->type == PortType::Untyped) dst_->type = type;
    if (dst_->type == PortType::Double && type == PortType::Int) {
      dst_->value = static_cast<double>(std::get<int>(v));
      return true;
    }
    if (dst_->type != type) return false;
    dst_->value = v;
    return true;
  }
  Entry* dst_ = nullptr;
};

template <class T>
void add(Factory& f, const std::string& id, NodeKind kind, PortsList ports) {
  f.registerBuilder({id, kind, std::move(ports), true}, [](const std::string& name, const NodeConfig& c) {
    return std::unique_ptr<TreeNode>(std::make_unique<T>(name, c));
  });
}

}  // namespace

namespace detail {

void registerV4Nodes(Factory& f) {
  using K = NodeKind;
  add<IfThenElse>(f, "IfThenElse", K::Control, {});
  add<WhileDoElse>(f, "WhileDoElse", K::Control, {});
  add<Switch<2>>(f, "Switch2", K::Control, Switch<2>::providedPorts());
  add<Switch<3>>(f, "Switch3", K::Control, Switch<3>::providedPorts());
  add<Switch<4>>(f, "Switch4", K::Control, Switch<4>::providedPorts());
  add<Switch<5>>(f, "Switch5", K::Control, Switch<5>::providedPorts());
  add<Switch<6>>(f, "Switch6", K::Control, Switch<6>::providedPorts());
  add<Sleep>(f, "Sleep", K::Action, Sleep::providedPorts());
  add<Delay>(f, "Delay", K::Decorator, Delay::providedPorts());
  add<RunOnce>(f, "RunOnce", K::Decorator, RunOnce::providedPorts());
  add<SetBlackboard>(f, "SetBlackboard", K::Action, SetBlackboard::providedPorts());
}

}  // namespace detail

}  // namespace sag::behavior
