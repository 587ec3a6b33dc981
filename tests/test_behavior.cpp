// The behaviour-tree engine against BehaviorTree.CPP v3 semantics (the documented table: for Sequence,
// ReactiveSequence and SequenceStar, what happens when a child returns FAILURE or RUNNING) and its XML format.
#include <gtest/gtest.h>

#include <deque>
#include <string>
#include <vector>

#include "behavior/bt.h"
#include "common/config.h"

using namespace sag::behavior;

namespace {

// A leaf that returns scripted statuses (the last one repeats) and records what happened to it.
struct Script {
  std::deque<Status> next;
  int ticks = 0, halts = 0, starts = 0;
  Status last = Status::Success;
};

class ScriptedAction : public StatefulActionNode {
 public:
  ScriptedAction(std::string n, Script* s) : StatefulActionNode(std::move(n)), s_(s) {}

 protected:
  Status pop() {
    ++s_->ticks;
    if (!s_->next.empty()) {
      s_->last = s_->next.front();
      s_->next.pop_front();
    }
    return s_->last;
  }
  Status onStart() override {
    ++s_->starts;
    return pop();
  }
  Status onRunning() override { return pop(); }
  void onHalted() override { ++s_->halts; }

 private:
  Script* s_;
};

class Flag : public ConditionNode {
 public:
  Flag(std::string n, bool* v, int* ticks) : ConditionNode(std::move(n)), v_(v), ticks_(ticks) {}

 protected:
  bool check() override {
    ++*ticks_;
    return *v_;
  }

 private:
  bool* v_;
  int* ticks_;
};

struct Fixture {
  Factory f;
  Script a, b;
  bool flag = true;
  int flag_ticks = 0;
  Fixture() {
    f.registerBuilder("A", NodeKind::Leaf, [this](const std::string& n, const Attributes&) {
      return std::make_unique<ScriptedAction>(n, &a);
    });
    f.registerBuilder("B", NodeKind::Leaf, [this](const std::string& n, const Attributes&) {
      return std::make_unique<ScriptedAction>(n, &b);
    });
    f.registerBuilder("Flag", NodeKind::Leaf, [this](const std::string& n, const Attributes&) {
      return std::make_unique<Flag>(n, &flag, &flag_ticks);
    });
  }
  Tree tree(const std::string& body) {
    return Tree::fromXml("<root main_tree_to_execute=\"T\"><BehaviorTree ID=\"T\">" + body + "</BehaviorTree></root>", f);
  }
};

}  // namespace

TEST(BehaviorTree, SequenceTicksARunningChildAgainAndRestartsAfterAFailure) {
  Fixture x;
  Tree t = x.tree("<Sequence><A/><B/></Sequence>");
  x.a.next = {Status::Success};
  x.b.next = {Status::Running, Status::Failure, Status::Success};
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(t.tickRoot(), Status::Failure);  // "Tick again": A not re-ticked while B runs
  EXPECT_EQ(x.a.ticks, 1);
  EXPECT_EQ(t.tickRoot(), Status::Success);  // "Restart" after the failure: A ticked again
  EXPECT_EQ(x.a.ticks, 2);
}

TEST(BehaviorTree, ReactiveSequenceRechecksConditionsAndHaltsTheRunningAction) {
  // The SAG pattern: <ReactiveSequence><ObjectInView/><Approach/></ReactiveSequence>.
  Fixture x;
  Tree t = x.tree("<ReactiveSequence><Flag/><A/></ReactiveSequence>");
  x.a.next = {Status::Running};
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(x.flag_ticks, 2);  // "Restart" on RUNNING: the condition is checked every tick
  x.flag = false;              // the object is lost
  EXPECT_EQ(t.tickRoot(), Status::Failure);
  EXPECT_EQ(x.a.halts, 1);  // the running action was interrupted
  EXPECT_EQ(t.root().children()[1]->status(), Status::Idle);
  x.flag = true;
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(x.a.starts, 2);  // started anew
}

TEST(BehaviorTree, SequenceStarTicksTheFailedChildAgain) {
  Fixture x;
  Tree t = x.tree("<SequenceStar><A/><B/></SequenceStar>");
  x.a.next = {Status::Success};
  x.b.next = {Status::Failure, Status::Success};
  EXPECT_EQ(t.tickRoot(), Status::Failure);
  EXPECT_EQ(t.tickRoot(), Status::Success);
  EXPECT_EQ(x.a.ticks, 1);  // "Tick again" on FAILURE: A not re-ticked
  EXPECT_EQ(x.b.ticks, 2);
}

TEST(BehaviorTree, FallbackTriesTheNextChildAndReactiveFallbackRechecks) {
  Fixture x;
  Tree t = x.tree("<Fallback><A/><B/></Fallback>");
  x.a.next = {Status::Failure};
  x.b.next = {Status::Running, Status::Success};
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(t.tickRoot(), Status::Success);
  EXPECT_EQ(x.a.ticks, 1);

  Fixture y;
  Tree r = y.tree("<ReactiveFallback><Flag/><A/></ReactiveFallback>");
  y.flag = false;
  y.a.next = {Status::Running};
  EXPECT_EQ(r.tickRoot(), Status::Running);
  y.flag = true;  // the condition now holds: the fallback succeeds and halts the action
  EXPECT_EQ(r.tickRoot(), Status::Success);
  EXPECT_EQ(y.a.halts, 1);
}

TEST(BehaviorTree, DecoratorsAndParallel) {
  Fixture x;
  Tree inv = x.tree("<Inverter><A/></Inverter>");
  x.a.next = {Status::Success};
  EXPECT_EQ(inv.tickRoot(), Status::Failure);

  Fixture y;
  Tree retry = y.tree("<RetryUntilSuccessful num_attempts=\"3\"><A/></RetryUntilSuccessful>");
  y.a.next = {Status::Failure, Status::Failure, Status::Success};
  EXPECT_EQ(retry.tickRoot(), Status::Success);  // three attempts within one tick
  EXPECT_EQ(y.a.ticks, 3);

  Fixture z;
  Tree rep = z.tree("<Repeat num_cycles=\"2\"><A/></Repeat>");
  z.a.next = {Status::Success, Status::Running, Status::Success};
  EXPECT_EQ(rep.tickRoot(), Status::Running);
  EXPECT_EQ(rep.tickRoot(), Status::Success);
  EXPECT_EQ(z.a.ticks, 3);

  Fixture w;
  Tree par = w.tree("<Parallel success_threshold=\"2\"><A/><B/></Parallel>");
  w.a.next = {Status::Success};
  w.b.next = {Status::Running, Status::Success};
  EXPECT_EQ(par.tickRoot(), Status::Running);
  EXPECT_EQ(par.tickRoot(), Status::Success);
  EXPECT_EQ(w.a.ticks, 1);  // a finished child is not ticked again
}

TEST(BehaviorTree, XmlWithSubTreesActionSyntaxAndObserver) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><Sequence name="sag"><SubTree ID="Search"/><Action ID="B" name="grasp"/></Sequence></BehaviorTree>
      <BehaviorTree ID="Search"><Condition ID="Flag" name="object_in_view"/></BehaviorTree>
    </root>)", x.f);
  std::vector<std::string> events;
  t.setObserver([&](const Node& n, Status, Status s) { events.push_back(n.name() + ":" + toString(s)); });
  x.b.next = {Status::Running, Status::Success};
  EXPECT_EQ(t.tickRoot(), Status::Running);
  EXPECT_EQ(t.tickRoot(), Status::Success);
  const std::vector<std::string> expected = {"object_in_view:SUCCESS", "grasp:RUNNING", "sag:RUNNING",
                                             "grasp:SUCCESS", "object_in_view:IDLE", "grasp:IDLE", "sag:SUCCESS"};
  EXPECT_EQ(events, expected);
}

TEST(BehaviorTree, BadXmlIsAClearError) {
  Fixture x;
  auto message = [&](const std::string& xml) {
    try {
      Tree::fromXml(xml, x.f, "sag.xml");
    } catch (const sag::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\"><Sequence>").find("sag.xml:1: malformed XML"), std::string::npos);
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\">\n<Nope/></BehaviorTree></root>").find("sag.xml:2: unknown node 'Nope'"),
            std::string::npos);
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\"><Inverter><A/><B/></Inverter></BehaviorTree></root>")
                .find("needs exactly one child"), std::string::npos);
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\"><Sequence/></BehaviorTree></root>").find("has no children"),
            std::string::npos);
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\"><SubTree ID=\"T\"/></BehaviorTree></root>").find("includes itself"),
            std::string::npos);
  EXPECT_NE(message("<root><BehaviorTree ID=\"T\"><Repeat num_cycles=\"x\"><A/></Repeat></BehaviorTree></root>")
                .find("attribute 'num_cycles': expected an integer"), std::string::npos);
}
