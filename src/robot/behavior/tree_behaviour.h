// TreeBehaviour: the Behaviour stage driven by a behaviour tree (BT.CPP v4/v3 XML, e.g. config/trees/sag.xml)
// whose leaves are the SAG nodes (sag_nodes.h). The tree ticks at tick_rate_hz (BT.CPP-style trees tick at
// 10-100 Hz); between its ticks the references are held, the arm's advanced along their velocities. Every node
// transition is an event; the phase is the SAG phase of the running leaf. When the tree fails, failure() names
// the leaf whose failure ended it and its parent ("ObjectInGripper failed (Grasp::30/ObjectInGripper::46 in
// LiftWhileHeld)"), with the leaf's own account when it gave one.
#pragma once

#include <string>

#include "robot/behavior/behaviour.h"
#include "robot/behavior/bt.h"
#include "robot/behavior/sag_context.h"

namespace sag::behavior {

struct TreeParams {
  std::string file;          // the tree XML
  std::string main_tree;     // the <BehaviorTree> to run ("": the file's main_tree_to_execute)
  double tick_rate_hz = 100; // [Hz]
  SagParams sag;
};

class TreeBehaviour : public Behaviour {
 public:
  // Loads and validates the tree (throws InputError naming the file, line and node). nav: the robot's map and
  // path for FollowPath (nullptr: FollowPath ends at once, the paper's straight walk); it must outlive the tree.
  TreeBehaviour(const TreeParams& p, const arm::ArmReference& home, const locomotion::BaseCommand& base0,
                EventQueue& events, navigation::Navigator* nav = nullptr);
  // (state, perception, t) => (references of the running SAG node)
  const References& tick(const RobotModel& model, const RobotState& st, const vision::PerceptionOut& p,
                         double t) override;
  const char* phase() const override { return ctx_.phase; }
  bool finished() const override { return status_ == Status::Success || status_ == Status::Failure; }
  bool succeeded() const override { return status_ == Status::Success; }
  const char* failure() const override;
  const SagStats& stats() const { return ctx_.stats; }
  const Tree& tree() const { return tree_; }

 private:
  TreeParams p_;
  SagContext ctx_;
  Factory factory_;
  Tree tree_;
  References out_;
  Status status_ = Status::Idle;
  // Why the tree failed: the last leaf that failed and its own account, if it gave one; failure() words it.
  const TreeNode* last_failed_ = nullptr;
  char failed_detail_[Event::kTextSize] = "";
  mutable char failure_[256] = "";
  void noteLeafFailure(const TreeNode& n);
  double next_tick_ = 0, t_tick_ = 0;
};

// A factory with every SAG node registered (for `sag tree`: validation, outline, TreeNodesModel).
void registerSagNodesForTools(Factory& f);

// Writes the tunings the XML may remap ({stop_depth_m}, {lost_after_s}, {confirm_frames}: double, {attempts}: int)
// into the main tree's blackboard, from the scenario's sag.* keys. Throws InputError "source:line: node ..." if
// the tree gives one of these entries another type (e.g. a std::string port reads {attempts}).
void setSagTunings(Tree& t, const SagParams& p, const std::string& source);

}  // namespace sag::behavior
