// A small behaviour-tree engine with BehaviorTree.CPP v3 semantics, reading its XML format (paper, Sec. IV:
// the SAG sequence runs in a behaviour tree based on BT.CPP 3.8). What the robot does, and in which order, is
// an XML file; C++ nodes only wrap conditions and actions (registered by ID in a Factory).
//
// Controls (v3 semantics):       child FAILURE     child RUNNING
//   Sequence                     restart           tick it again
//   ReactiveSequence             restart           restart (earlier children re-checked every tick)
//   SequenceStar                 tick it again     tick it again
//   Fallback / ReactiveFallback: the same with SUCCESS and FAILURE swapped (Fallback keeps its place on
//   RUNNING, ReactiveFallback re-ticks from the first child).
//   Parallel(success_threshold, failure_threshold): ticks all children; thresholds as in BT.CPP v3.
// Decorators: Inverter, ForceSuccess, ForceFailure, RetryUntilSuccessful(num_attempts), Repeat(num_cycles).
// Leaves: ConditionNode (Success/Failure, never Running) and StatefulActionNode (onStart/onRunning/onHalted).
// Halting a node halts its running children; a halted node is Idle again.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sag::behavior {

enum class Status { Idle, Running, Success, Failure };
const char* toString(Status s);

// XML attributes of a node (ports are plain strings here; the node parses what it needs).
using Attributes = std::map<std::string, std::string>;

class Node {
 public:
  explicit Node(std::string name) : name_(std::move(name)) {}
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  Status tick();
  void halt();
  Status status() const { return status_; }
  const std::string& name() const { return name_; }
  const std::vector<std::unique_ptr<Node>>& children() const { return children_; }
  void addChild(std::unique_ptr<Node> c) { children_.push_back(std::move(c)); }
  // Called on every status change of any node of the tree (set by Tree): for events.jsonl.
  std::function<void(const Node&, Status, Status)>* observer = nullptr;

 protected:
  virtual Status onTick() = 0;
  virtual void onHalt() {}
  void haltChildren(size_t from = 0);
  std::vector<std::unique_ptr<Node>> children_;

 private:
  void setStatus(Status s);
  std::string name_;
  Status status_ = Status::Idle;
};

// A check of the world: Success or Failure.
class ConditionNode : public Node {
 public:
  using Node::Node;

 protected:
  virtual bool check() = 0;
  Status onTick() final { return check() ? Status::Success : Status::Failure; }
};

// An action that takes time (BT.CPP StatefulActionNode).
class StatefulActionNode : public Node {
 public:
  using Node::Node;

 protected:
  virtual Status onStart() = 0;    // first tick
  virtual Status onRunning() = 0;  // later ticks while Running
  virtual void onHalted() {}       // interrupted while Running
  Status onTick() final;
  void onHalt() final;

 private:
  bool started_ = false;
};

// Throws std::invalid_argument with a message naming the attribute when an attribute is bad.
using NodeBuilder = std::function<std::unique_ptr<Node>(const std::string& name, const Attributes& attrs)>;

enum class NodeKind { Control, Decorator, Leaf };  // how many children: >= 1, exactly 1, none

class Factory {
 public:
  Factory();  // the built-in controls and decorators are registered
  void registerBuilder(const std::string& id, NodeKind kind, NodeBuilder b) { builders_[id] = {kind, std::move(b)}; }
  bool has(const std::string& id) const { return builders_.count(id) != 0; }
  NodeKind kind(const std::string& id) const { return builders_.at(id).kind; }
  std::unique_ptr<Node> create(const std::string& id, const std::string& name, const Attributes& attrs) const;

 private:
  struct Entry {
    NodeKind kind;
    NodeBuilder build;
  };
  std::map<std::string, Entry> builders_;
};

class Tree {
 public:
  // Parses BT.CPP v3 XML: <root main_tree_to_execute="ID"><BehaviorTree ID="ID">...</BehaviorTree>...</root>,
  // with <SubTree ID="..."/> references. Throws InputError naming the source, the line and the problem.
  static Tree fromXml(const std::string& xml, const Factory& f, const std::string& source = "<string>");
  static Tree fromFile(const std::string& path, const Factory& f);

  Status tickRoot() { return root_->tick(); }
  void haltTree() { root_->halt(); }
  Node& root() { return *root_; }
  // Status changes of every node (name, previous, new), e.g. to write behaviour-tree events.
  void setObserver(std::function<void(const Node&, Status, Status)> f);

 private:
  std::unique_ptr<Node> root_;
  std::unique_ptr<std::function<void(const Node&, Status, Status)>> observer_;
};

}  // namespace sag::behavior
