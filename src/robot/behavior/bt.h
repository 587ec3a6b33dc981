// A small behaviour-tree engine with BehaviorTree.CPP v4 semantics, reading the BT.CPP v4 XML format and the v3
// one (paper, Sec. IV: the SAG sequence runs in a behaviour tree based on BT.CPP). What the robot does, and in
// which order, is an XML file; C++ nodes only wrap conditions and actions, registered by ID in a Factory, and
// exchange data through typed ports and a blackboard (blackboard.h).
//
// Controls (BT.CPP v4 src/controls/*.cpp); "restart" = the next tick starts from the first child:
//                        child SUCCESS         child FAILURE                child RUNNING
//   Sequence             tick the next one     FAILURE, restart             RUNNING, tick it again next time
//   SequenceWithMemory   tick the next one     FAILURE, tick it again next  RUNNING, tick it again next time
//                        (v3: SequenceStar)    time (also after a halt)
//   ReactiveSequence     tick the next one     FAILURE, halt all, restart   RUNNING, halt the others, restart
//   Fallback             SUCCESS, restart      tick the next one            RUNNING, tick it again next time
//   ReactiveFallback     SUCCESS, halt all,    tick the next one            RUNNING, halt the others, restart
//                        restart
//   After the last child a Sequence returns SUCCESS and a Fallback FAILURE, and both restart.
//   Parallel(success_count=-1, failure_count=1) (v3: success_threshold, failure_threshold): ticks every child
//     that has not finished yet, in order; SUCCESS once success_count children succeeded, FAILURE once
//     failure_count failed or success_count is out of reach; then halts the running ones. A negative count
//     means n + count + 1 (-1 = all n children).
// Decorators (src/decorators/*): Inverter (SUCCESS <-> FAILURE), ForceSuccess, ForceFailure,
//   RetryUntilSuccessful(num_attempts; -1 = forever): ticks a failed child again, within the same tickOnce(),
//   Repeat(num_cycles; -1 = forever): ticks a successful child again, within the same tickOnce(); FAILURE ends it,
//   Timeout(msec): FAILURE and halts the child once it has been RUNNING for msec of the TREE's time (0: never),
//   KeepRunningUntilFailure: SUCCESS -> RUNNING, FAILURE -> FAILURE,
//   SubTree: the root of another <BehaviorTree>, with its own blackboard. RUNNING passes through all of them.
// More of BT.CPP v4 (bt_nodes_v4.cpp): IfThenElse, WhileDoElse, Switch2..Switch6, Sleep(msec), Delay(delay_msec),
//   RunOnce(then_skip), SetBlackboard(value, output_key). SKIPPED (RunOnce after its run): a Sequence or Fallback
//   goes on to the next child and is SKIPPED itself when every child was; a reactive control resets a skipped
//   child; decorators pass it through. <include path="..."/> in <root> loads another file's trees (the path
//   relative to the including file).
// Leaves: AlwaysSuccess, AlwaysFailure; registered SyncActionNode/ConditionNode (never RUNNING) and
// StatefulActionNode (onStart, then onRunning while RUNNING, onHalted when interrupted while RUNNING).
// Halting a node halts its RUNNING children and resets every child to IDLE; a decorator resets its child when
// the child finishes; a tickOnce() that finishes resets the root. A node is halted only while RUNNING.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "robot/behavior/blackboard.h"

namespace sag::behavior {

// Skipped (BT.CPP v4's SKIPPED): the node asks to be treated as if it were not there (RunOnce after its run).
enum class Status { Idle, Running, Success, Failure, Skipped };
const char* toString(Status s);
inline bool completed(Status s) { return s == Status::Success || s == Status::Failure; }  // BT.CPP's isStatusCompleted

enum class NodeKind { Action, Condition, Control, Decorator, SubTree };
const char* toString(NodeKind k);  // the TreeNodesModel element: "Action", ...

// ---- Ports (BT.CPP basic_types.h) --------------------------------------------------------------------------

enum class PortDirection { Input, Output, InOut };

struct PortInfo {
  PortDirection direction = PortDirection::Input;
  PortType type = PortType::Untyped;
  std::string description;
  bool has_default = false;
  std::string default_text;  // as if written in the XML: a literal, or "{key}" for an output port
};
using PortsList = std::map<std::string, PortInfo, std::less<>>;

template <class T>
std::pair<std::string, PortInfo> makePort(PortDirection d, std::string_view name, std::string_view description) {
  return {std::string(name), PortInfo{d, portTypeOf<T>(), std::string(description), false, {}}};
}
template <class T>
std::pair<std::string, PortInfo> InputPort(std::string_view name, std::string_view description = {}) {
  return makePort<T>(PortDirection::Input, name, description);
}
template <class T>
std::pair<std::string, PortInfo> InputPort(std::string_view name, const T& default_value,
                                           std::string_view description) {
  auto p = makePort<T>(PortDirection::Input, name, description);
  p.second.has_default = true;
  p.second.default_text = formatValue(PortValue(std::in_place_type<T>, default_value));
  return p;
}
template <class T>
std::pair<std::string, PortInfo> OutputPort(std::string_view name, std::string_view description = {}) {
  return makePort<T>(PortDirection::Output, name, description);
}
// An output written to `default_key` ("{key}") unless the XML remaps it.
template <class T>
std::pair<std::string, PortInfo> OutputPort(std::string_view name, std::string_view default_key,
                                            std::string_view description) {
  auto p = makePort<T>(PortDirection::Output, name, description);
  p.second.has_default = true;
  p.second.default_text = std::string(default_key);
  return p;
}
template <class T>
std::pair<std::string, PortInfo> BidirectionalPort(std::string_view name, std::string_view description = {}) {
  return makePort<T>(PortDirection::InOut, name, description);
}
// A port of any type (BT.CPP's AnyTypeAllowed): a {key} binds the entry without typing it, a literal stays text.
inline std::pair<std::string, PortInfo> AnyPort(PortDirection d, std::string_view name, std::string_view description) {
  return {std::string(name), PortInfo{d, PortType::Untyped, std::string(description), false, {}}};
}

// A port of one node as loaded: a literal parsed to the port's type, or the blackboard entry it reads/writes.
struct PortBinding {
  std::string name;
  PortDirection direction = PortDirection::Input;
  PortType type = PortType::Untyped;
  std::string text;        // as written in the XML (or the default), for outline()
  Entry* entry = nullptr;  // {key}: resolved at load
  PortValue literal;       // otherwise
};

class TreeNode;
// What the tree shares with its nodes: the clock, the status observer and BT.CPP's wake-up signal.
struct TreeContext {
  double now_s = 0.0;
  std::function<void(const TreeNode&, Status, Status)> observer;
  bool wake_up = false;  // a node handed the flow back and asks to be ticked again at once
};

// Everything a node is built with (filled by the XML loader).
struct NodeConfig {
  std::string registration_id;
  std::string path;                  // unique in the tree: "Sub::3/approach" (name, or ID::uid when unnamed, as BT.CPP)
  std::uint16_t uid = 0;             // 1, 2, ... in depth-first order
  std::string subtree_id;            // a SubTree node: the <BehaviorTree> it expands
  int line = 0;                      // in the XML
  std::vector<PortBinding> ports;    // sorted by name
  Blackboard* blackboard = nullptr;  // the scope of the <BehaviorTree> the node is in
  TreeContext* context = nullptr;
};

// ---- Nodes (BT.CPP tree_node.h, action_node.h, condition_node.h, control_node.h, decorator_node.h) ----------

class TreeNode {
 public:
  TreeNode(std::string name, NodeConfig config) : name_(std::move(name)), config_(std::move(config)) {}
  virtual ~TreeNode() = default;
  TreeNode(const TreeNode&) = delete;
  TreeNode& operator=(const TreeNode&) = delete;

  virtual NodeKind kind() const = 0;
  virtual Status executeTick();  // tick() and record the new status
  void haltNode();               // halt() and back to IDLE
  void resetStatus();            // back to IDLE without halting
  Status status() const { return status_; }
  const std::string& name() const { return name_; }
  const std::string& registrationID() const { return config_.registration_id; }
  const std::string& fullPath() const { return config_.path; }
  std::uint16_t uid() const { return config_.uid; }
  const NodeConfig& config() const { return config_; }
  double now() const { return config_.context ? config_.context->now_s : 0.0; }  // the tree's (simulated) time
  const std::vector<TreeNode*>& children() const { return children_; }           // none for a leaf

  // False if the port does not exist, is an output, or its blackboard entry is not set (or of another type).
  template <class T>
  bool getInput(std::string_view port, T& out) const;
  // False if the port does not exist, is an input, or the types differ.
  template <class T>
  bool setOutput(std::string_view port, const T& v);

 protected:
  virtual Status tick() = 0;
  virtual void halt() {}  // called only while RUNNING
  void setStatus(Status s);
  std::vector<TreeNode*> children_;  // filled by ControlNode::addChild, DecoratorNode::setChild

 private:
  const PortBinding* findPort(std::string_view port) const;
  std::string name_;
  NodeConfig config_;
  Status status_ = Status::Idle;
};

class ActionNodeBase : public TreeNode {
 public:
  using TreeNode::TreeNode;
  static constexpr NodeKind kKind = NodeKind::Action;
  NodeKind kind() const override { return kKind; }
};

// An action that completes within its tick: SUCCESS or FAILURE, RUNNING is a std::logic_error.
class SyncActionNode : public ActionNodeBase {
 public:
  using ActionNodeBase::ActionNodeBase;
  Status executeTick() override;
};
using ActionNode = SyncActionNode;

// A check of the world: SUCCESS or FAILURE, RUNNING is a std::logic_error.
class ConditionNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  static constexpr NodeKind kKind = NodeKind::Condition;
  NodeKind kind() const override { return kKind; }
  Status executeTick() override;
};

// An action that takes time.
class StatefulActionNode : public ActionNodeBase {
 public:
  using ActionNodeBase::ActionNodeBase;

 protected:
  virtual Status onStart() = 0;    // first tick (from IDLE)
  virtual Status onRunning() = 0;  // later ticks while RUNNING
  virtual void onHalted() = 0;     // interrupted while RUNNING
  Status tick() final;
  void halt() final { onHalted(); }
};

class ControlNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  static constexpr NodeKind kKind = NodeKind::Control;
  NodeKind kind() const override { return kKind; }
  virtual void addChild(TreeNode* child) { children_.push_back(child); }

 protected:
  void halt() override { resetChildren(); }
  void haltChild(size_t i);  // halt it if RUNNING, then IDLE
  void resetChildren() { haltChildren(0); }
  void haltChildren(size_t first);
};

class DecoratorNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  static constexpr NodeKind kKind = NodeKind::Decorator;
  NodeKind kind() const override { return kKind; }
  Status executeTick() override;  // a finished child is reset to IDLE
  void setChild(TreeNode* child) {
    child_ = child;
    children_.assign(1, child);
  }
  TreeNode* child() const { return child_; }

 protected:
  void halt() override { resetChild(); }
  void resetChild();  // halt it if RUNNING, then IDLE
  TreeNode* child_ = nullptr;
};

// ---- Factory (BT.CPP bt_factory.h) -----------------------------------------------------------------------

struct NodeManifest {
  std::string id;
  NodeKind kind = NodeKind::Action;
  PortsList ports;
  bool builtin = false;
};
using NodeBuilder = std::function<std::unique_ptr<TreeNode>(const std::string& name, const NodeConfig& config)>;

class Tree;

namespace detail {  // C++17 (the test binaries are built as C++17): does T have providedPorts()?
template <class T, class = void>
struct HasPorts : std::false_type {};
template <class T>
struct HasPorts<T, std::void_t<decltype(T::providedPorts())>> : std::true_type {};
}  // namespace detail

class Factory {
 public:
  Factory();  // the built-in controls, decorators and leaves are registered

  // T(const std::string& name, const NodeConfig& config, extra...) and, if it has ports, static PortsList
  // providedPorts(); T derives from one of the node kinds above. Throws std::logic_error if `id` is taken.
  template <class T, class... Extra>
  void registerNodeType(const std::string& id, Extra... extra) {
    static_assert(std::is_base_of_v<TreeNode, T>, "a node derives from SyncActionNode, ConditionNode, ...");
    NodeManifest m{id, T::kKind, {}, false};
    if constexpr (detail::HasPorts<T>::value) m.ports = T::providedPorts();
    registerBuilder(std::move(m), [=](const std::string& name, const NodeConfig& config) -> std::unique_ptr<TreeNode> {
      return std::make_unique<T>(name, config, extra...);
    });
  }
  void registerBuilder(NodeManifest manifest, NodeBuilder builder);
  const NodeManifest* manifest(std::string_view id) const;  // nullptr if not registered
  std::unique_ptr<TreeNode> instantiate(std::string_view id, const std::string& name, const NodeConfig& c) const;

  // <root BTCPP_format="4"><TreeNodesModel>...</TreeNodesModel></root> of the registered non-built-in nodes,
  // as Groot2 loads it: <Action ID="X"><input_port name="p" type="double" default="1">text</input_port>...
  std::string treeNodesModelXml() const;

  // main_tree: the <BehaviorTree> to run instead of the file's main_tree_to_execute ("" = the file's).
  Tree createTreeFromText(const std::string& xml, const std::string& source = "<string>",
                          const std::string& main_tree = "") const;
  Tree createTreeFromFile(const std::string& path, const std::string& main_tree = "") const;

 private:
  struct Registered {
    NodeManifest manifest;
    NodeBuilder build;
  };
  std::map<std::string, Registered, std::less<>> nodes_;
  bool registering_builtins_ = false;
};

// ---- Tree -------------------------------------------------------------------------------------------------

class Tree {
 public:
  // Parses BT.CPP v4 (<root BTCPP_format="4">) or v3 XML and builds the main tree. Throws sag::InputError
  // "source:line: node 'name' (ID): problem" for any bad file (see tests/test_behavior.cpp for the list).
  static Tree fromXml(const std::string& xml, const Factory& f, const std::string& source = "<string>",
                      const std::string& main_tree = "");
  static Tree fromFile(const std::string& path, const Factory& f, const std::string& main_tree = "");

  Tree(Tree&&) noexcept;
  Tree& operator=(Tree&&) noexcept;
  ~Tree();  // halts a running tree (without telling the observer)

  // One tick at the simulated time `now_s` (what nodes read with now()), repeated at once while a node asks
  // for it (BT.CPP's wake-up, see bt_nodes.cpp); a finished root is reset to IDLE.
  Status tickOnce(double now_s) { return tick(now_s, true); }
  Status tickExactlyOnce(double now_s) { return tick(now_s, false); }
  void haltTree();
  double now() const { return ctx_->now_s; }

  TreeNode& root() { return *nodes_.front(); }
  const TreeNode& root() const { return *nodes_.front(); }
  Blackboard& blackboard() { return *blackboards_.front(); }  // the main tree's
  // Every node, depth first from the root (parents before children), with their SubTrees expanded.
  const std::vector<std::unique_ptr<TreeNode>>& nodes() const { return nodes_; }
  // Every status change of every node (node, previous, new); set it once, before ticking.
  void setObserver(std::function<void(const TreeNode&, Status, Status)> f) { ctx_->observer = std::move(f); }

  // One line per node, indented by depth: `ID "name" port=value ...`; a SubTree is `SubTree[TreeID] "name"
  // remaps...` with its tree expanded below it.
  std::string outline() const;

 private:
  friend class TreeBuilder;
  Tree();
  Status tick(double now_s, bool again_if_woken);
  void haltSilently();                // on destruction and move assignment
  std::unique_ptr<TreeContext> ctx_;  // on the heap: nodes point to it and a Tree moves
  std::vector<std::unique_ptr<Blackboard>> blackboards_;
  std::vector<std::unique_ptr<TreeNode>> nodes_;  // last: destroyed before what they point to
};

namespace detail {  // bt_nodes.cpp
void registerBuiltinNodes(Factory& f);
void registerV4Nodes(Factory& f);  // bt_nodes_v4.cpp: IfThenElse, WhileDoElse, Switch2..6, Sleep, Delay, RunOnce,
                                   // SetBlackboard
std::unique_ptr<DecoratorNode> makeSubTreeNode(const std::string& name, const NodeConfig& config);
}  // namespace detail

// ---- Ports, inline: no allocation, the entry was resolved at load ------------------------------------------

template <class T>
bool TreeNode::getInput(std::string_view port, T& out) const {
  const PortBinding* b = findPort(port);
  if (!b || b->direction == PortDirection::Output) return false;
  const T* v = std::get_if<T>(b->entry ? &b->entry->value : &b->literal);
  if (!v) return false;
  out = *v;
  return true;
}

// A port that must be readable at tick time (a {key} not set yet is a tree bug, as BT.CPP's RuntimeError).
template <class T>
T require(const TreeNode& n, std::string_view port) {
  T v{};
  if (!n.getInput(port, v)) {
    throw std::runtime_error("node '" + n.fullPath() + "': port '" + std::string(port) + "' is not set");
  }
  return v;
}

template <class T>
bool TreeNode::setOutput(std::string_view port, const T& v) {
  const PortBinding* b = findPort(port);
  if (!b || b->direction == PortDirection::Input || !b->entry || b->type != portTypeOf<T>()) return false;
  if (T* p = std::get_if<T>(&b->entry->value)) {
    *p = v;
  } else {
    b->entry->value.template emplace<T>(v);
  }
  return true;
}

}  // namespace sag::behavior
