// The behaviour-tree engine against BehaviorTree.CPP v4's semantics (src/controls/*.cpp, src/decorators/*.cpp,
// xml_parsing.cpp, blackboard.cpp; the status table is at the top of behavior/bt.h), its v4 and v3 XML
// formats, typed ports through the blackboard, precise errors for bad files, and an allocation-free tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "robot/behavior/bt.h"
#include "robot/behavior/tree_behaviour.h"
#include "common/config.h"
#include "support/alloc_counter.h"
#include "support/scratch.h"

using namespace sag::behavior;

namespace {

constexpr Status I = Status::Idle, R = Status::Running, S = Status::Success, F = Status::Failure;

// Scripted statuses for a leaf (the last one repeats) and what happened to it.
struct Script {
  std::deque<Status> next;
  int ticks = 0, starts = 0, halts = 0;
  Status last = S;
  Status pop() {
    ++ticks;
    if (!next.empty()) {
      last = next.front();
      next.pop_front();
    }
    return last;
  }
};

class Stateful : public StatefulActionNode {
 public:
  Stateful(const std::string& n, const NodeConfig& c, Script* s) : StatefulActionNode(n, c), s_(s) {}

 protected:
  Status onStart() override {
    ++s_->starts;
    return s_->pop();
  }
  Status onRunning() override { return s_->pop(); }
  void onHalted() override { ++s_->halts; }

 private:
  Script* s_;
};

class Flag : public ConditionNode {
 public:
  Flag(const std::string& n, const NodeConfig& c, bool* v, int* ticks) : ConditionNode(n, c), v_(v), ticks_(ticks) {}

 protected:
  Status tick() override {
    ++*ticks_;
    return *v_ ? S : F;
  }

 private:
  bool* v_;
  int* ticks_;
};

// Ports of every supported type; records what it read.
struct Read {
  bool b = false;
  int i = 0;
  double d = 0;
  std::string s;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};
class Probe : public SyncActionNode {
 public:
  Probe(const std::string& n, const NodeConfig& c, std::vector<Read>* out) : SyncActionNode(n, c), out_(out) {}
  static PortsList providedPorts() {
    return {InputPort<bool>("b", "a flag"), InputPort<int>("i", "a count"), InputPort<double>("d", 1.5, "a double"),
            InputPort<std::string>("s", std::string("none"), "a word"), InputPort<Eigen::Vector3d>("v", "a point")};
  }

 protected:
  Status tick() override {
    Read r;
    const bool ok =
        getInput("b", r.b) && getInput("i", r.i) && getInput("d", r.d) && getInput("s", r.s) && getInput("v", r.v);
    if (ok) out_->push_back(r);
    return ok ? S : F;
  }

 private:
  std::vector<Read>* out_;
};

// out = value: a literal through a port into the blackboard.
class Writer : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() {
    return {InputPort<Eigen::Vector3d>("value"), OutputPort<Eigen::Vector3d>("out", "where value goes")};
  }

 protected:
  Status tick() override {
    Eigen::Vector3d v;
    return getInput("value", v) && setOutput("out", v) ? S : F;
  }
};

// Reads a point and a gain (default 1); FAILURE while the point is not on the blackboard yet.
class Reader : public SyncActionNode {
 public:
  Reader(const std::string& n, const NodeConfig& c, std::vector<Eigen::Vector4d>* out)
      : SyncActionNode(n, c), out_(out) {}
  static PortsList providedPorts() {
    return {InputPort<Eigen::Vector3d>("in", "a point"), InputPort<double>("gain", 1.0, "a gain")};
  }

 protected:
  Status tick() override {
    Eigen::Vector3d p;
    double g = 0;
    if (!getInput("in", p) || !getInput("gain", g)) return F;
    out_->push_back(Eigen::Vector4d(p.x(), p.y(), p.z(), g));
    return S;
  }

 private:
  std::vector<Eigen::Vector4d>* out_;
};

class Counter : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {BidirectionalPort<int>("count", "incremented every tick")}; }

 protected:
  Status tick() override {
    int n = 0;
    getInput("count", n);  // unset: start from 0
    setOutput("count", n + 1);
    return S;
  }
};

// Writes {mark} unless the XML says where (an output port with a default key).
class Marker : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {OutputPort<int>("mark", "{mark}", "set to 7")}; }

 protected:
  Status tick() override { return setOutput("mark", 7) ? S : F; }
};

// Breaks the SyncActionNode contract.
class Liar : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;

 protected:
  Status tick() override { return R; }
};

class Clock : public SyncActionNode {
 public:
  Clock(const std::string& n, const NodeConfig& c, std::vector<double>* out) : SyncActionNode(n, c), out_(out) {}

 protected:
  Status tick() override {
    out_->push_back(now());
    return S;
  }

 private:
  std::vector<double>* out_;
};

struct Fixture {
  Factory f;
  Script a, b, c;
  bool flag = true;
  int flag_ticks = 0;
  std::vector<Read> probed;
  std::vector<Eigen::Vector4d> read;
  double t = 0;
  Fixture() {
    f.registerNodeType<Stateful>("A", &a);
    f.registerNodeType<Stateful>("B", &b);
    f.registerNodeType<Stateful>("C", &c);
    f.registerNodeType<Flag>("Flag", &flag, &flag_ticks);
    f.registerNodeType<Probe>("Probe", &probed);
    f.registerNodeType<Writer>("Writer");
    f.registerNodeType<Reader>("Reader", &read);
    f.registerNodeType<Counter>("Counter");
    f.registerNodeType<Marker>("Marker");
    f.registerNodeType<Liar>("Liar");
  }
  Tree tree(const std::string& body) {
    return Tree::fromXml("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\">" + body + "</BehaviorTree></root>", f);
  }
  Status tick(Tree& tree) { return tree.tickOnce(t += 0.1); }
};

std::string message(const Factory& f, const std::string& xml) {
  try {
    Tree::fromXml(xml, f, "bad.xml");
  } catch (const sag::InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string v4(const std::string& body) {  // line 1: <root>, line 2: <BehaviorTree>, line 3: the body
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\">\n" + body + "\n</BehaviorTree>\n</root>";
}

}  // namespace

// ---- Controls ---------------------------------------------------------------------------------------------

TEST(Sequence, TicksARunningChildAgainAndRestartsAfterAFailure) {
  Fixture x;
  Tree t = x.tree("<Sequence><A/><B/></Sequence>");
  x.a.next = {S};
  x.b.next = {R, F, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), F);  // RUNNING: B ticked again, A not
  EXPECT_EQ(x.a.ticks, 1);
  EXPECT_EQ(x.tick(t), S);  // FAILURE: restart, A ticked again
  EXPECT_EQ(x.a.ticks, 2);
  for (const auto& n : t.nodes()) EXPECT_EQ(n->status(), I) << n->fullPath();  // finished: all reset
}

TEST(Sequence, IsHaltedWithItsRunningChildAndRestarts) {
  Fixture x;
  Tree t = x.tree("<ReactiveSequence><Flag/><Sequence><A/><B/></Sequence></ReactiveSequence>");
  x.b.next = {R};
  EXPECT_EQ(x.tick(t), R);
  x.flag = false;
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.b.halts, 1);  // halting the Sequence halted its running child
  x.flag = true;
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.a.ticks, 2);  // the halted Sequence starts from its first child again
}

TEST(SequenceWithMemory, TicksTheFailedChildAgainAndKeepsItsPlaceWhenHalted) {
  Fixture x;
  Tree t = x.tree("<SequenceWithMemory><A/><B/></SequenceWithMemory>");
  x.a.next = {S};
  x.b.next = {F, R};
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.a.ticks, 1);  // FAILURE: B ticked again, A not
  EXPECT_EQ(x.b.starts, 2);
  t.haltTree();
  EXPECT_EQ(x.b.halts, 1);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.a.ticks, 1);  // BT.CPP's halt() keeps the index too
  EXPECT_EQ(x.b.starts, 3);
}

TEST(SequenceWithMemory, HandsTheFlowBackAfterASynchronousChild) {
  Fixture x;
  Tree t = x.tree("<SequenceWithMemory><A/><B/></SequenceWithMemory>");
  EXPECT_EQ(t.tickExactlyOnce(0.1), R);  // A finished within its first tick: RUNNING + wake-up
  EXPECT_EQ(x.b.ticks, 0);
  EXPECT_EQ(t.tickExactlyOnce(0.2), S);
  EXPECT_EQ(t.tickOnce(0.3), S);  // tickOnce ticks again at once when woken up
  EXPECT_EQ(x.a.ticks, 2);
  EXPECT_EQ(x.b.ticks, 2);
}

TEST(ReactiveSequence, RechecksConditionsEveryTickAndHaltsTheRunningAction) {
  Fixture x;  // the SAG pattern: <ReactiveSequence><ObjectInView/><Approach/></ReactiveSequence>
  Tree t = x.tree("<ReactiveSequence><Flag/><A/></ReactiveSequence>");
  x.a.next = {R};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.flag_ticks, 2);  // RUNNING: restart, the condition is checked every tick
  x.flag = false;
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.a.halts, 1);
  EXPECT_EQ(t.root().children()[1]->status(), I);
  x.flag = true;
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.a.starts, 2);
}

TEST(ReactiveSequence, AnEarlierChildRunningHaltsALaterOne) {
  Fixture x;
  Tree t = x.tree("<ReactiveSequence><A/><B/></ReactiveSequence>");
  x.a.next = {S, R};
  x.b.next = {R};
  EXPECT_EQ(x.tick(t), R);  // A succeeded, B runs
  EXPECT_EQ(x.tick(t), R);  // A runs again: B is halted
  EXPECT_EQ(x.b.halts, 1);
  EXPECT_EQ(t.root().children()[1]->status(), I);
}

TEST(Fallback, TriesTheNextChildKeepsItsPlaceWhileRunningAndRestartsAfterSuccess) {
  Fixture x;
  Tree t = x.tree("<Fallback><A/><B/></Fallback>");
  x.a.next = {F};
  x.b.next = {R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 1);  // RUNNING: B ticked again, A not
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 2);  // SUCCESS: restart
  x.b.next = {F};
  EXPECT_EQ(x.tick(t), F);  // every child failed
}

TEST(ReactiveFallback, RechecksTheConditionAndHaltsTheActionWhenItHolds) {
  Fixture x;
  Tree t = x.tree("<ReactiveFallback><Flag/><A/></ReactiveFallback>");
  x.flag = false;
  x.a.next = {R};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.flag_ticks, 2);
  x.flag = true;
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.halts, 1);
}

TEST(Parallel, ByDefaultNeedsAllToSucceedAndOneToFail) {
  Fixture x;
  Tree t = x.tree("<Parallel><A/><B/></Parallel>");
  x.a.next = {S};
  x.b.next = {R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 1);  // a finished child is not ticked again
  x.a.next = {F};
  x.b.next = {R};
  EXPECT_EQ(x.tick(t), F);  // one failure: all-must-succeed is out of reach
  EXPECT_EQ(x.b.ticks, 2);  // decided before B was ticked
}

TEST(Parallel, DecidesOnTheCountsAndHaltsTheRunningChildren) {
  Fixture x;
  Tree t = x.tree("<Parallel success_count=\"1\" failure_count=\"2\"><A/><B/><C/></Parallel>");
  x.a.next = {F};
  x.b.next = {R};
  x.c.next = {F};
  EXPECT_EQ(x.tick(t), F);  // two failures
  EXPECT_EQ(x.b.halts, 1);
  x.a.next = {R};
  x.c.next = {S};
  EXPECT_EQ(x.tick(t), S);  // one success
  EXPECT_EQ(x.a.halts, 1);
  EXPECT_EQ(x.b.halts, 2);

  Fixture y;
  Tree u = y.tree("<Parallel success_count=\"2\" failure_count=\"3\"><A/><B/><C/></Parallel>");
  y.a.next = {F};
  y.b.next = {F};
  y.c.next = {R};
  EXPECT_EQ(y.tick(u), F);  // 2 failures of 3: two successes are out of reach
  EXPECT_EQ(y.c.ticks, 0);
}

// ---- Decorators -------------------------------------------------------------------------------------------

TEST(Decorators, MapTheFinalStatusAndPassRunningThrough) {
  struct Case {
    const char* id;
    Status on_success, on_failure;
  };
  for (const Case& k : {Case{"Inverter", F, S}, Case{"ForceSuccess", S, S}, Case{"ForceFailure", F, F},
                        Case{"KeepRunningUntilFailure", R, F}}) {
    const std::string xml = std::string("<") + k.id + "><A/></" + k.id + ">";
    for (const Status child : {S, F, R}) {
      Fixture x;
      Tree t = x.tree(xml);
      x.a.next = {child};
      const Status expected = child == S ? k.on_success : child == F ? k.on_failure : R;
      EXPECT_EQ(x.tick(t), expected) << k.id << " " << toString(child);
      if (child != R) {
        EXPECT_EQ(t.root().children()[0]->status(), I) << k.id;  // a finished child is reset
      }
    }
  }
}

TEST(KeepRunningUntilFailure, RestartsASuccessfulChildEveryTick) {
  Fixture x;
  Tree t = x.tree("<KeepRunningUntilFailure><A/></KeepRunningUntilFailure>");
  x.a.next = {S, S, F};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.a.starts, 3);
}

TEST(RetryUntilSuccessful, RetriesAFailingChildUpToNumAttempts) {
  Fixture x;
  Tree t = x.tree("<RetryUntilSuccessful num_attempts=\"3\"><A/></RetryUntilSuccessful>");
  x.a.next = {F, F, S};
  EXPECT_EQ(x.tick(t), S);  // three attempts within one tickOnce (woken up after each)
  EXPECT_EQ(x.a.ticks, 3);
  x.a.next = {F, F, F, S};
  EXPECT_EQ(x.tick(t), F);  // all three failed
  EXPECT_EQ(x.a.ticks, 6);

  Fixture y;
  Tree u = y.tree("<RetryUntilSuccessful num_attempts=\"3\"><A/></RetryUntilSuccessful>");
  y.a.next = {F, F, S};
  EXPECT_EQ(u.tickExactlyOnce(0.1), R);  // one attempt per tick
  EXPECT_EQ(u.tickExactlyOnce(0.2), R);
  EXPECT_EQ(u.tickExactlyOnce(0.3), S);
  y.a.next = {R, F, S};
  EXPECT_EQ(u.tickExactlyOnce(0.4), R);
  EXPECT_EQ(u.tickExactlyOnce(0.5), S);  // failed after running: retried within the same tick
  EXPECT_EQ(y.a.starts, 5);
  y.a.next = {R};
  EXPECT_EQ(u.tickExactlyOnce(0.6), R);
  u.haltTree();
  EXPECT_EQ(y.a.halts, 1);  // halting the decorator halts its child
}

TEST(RetryUntilSuccessful, MinusOneRetriesForever) {
  Fixture x;
  Tree t = x.tree("<RetryUntilSuccessful num_attempts=\"-1\"><A/></RetryUntilSuccessful>");
  x.a.next = {F};
  for (int i = 0; i < 50; ++i) EXPECT_EQ(t.tickExactlyOnce(i * 0.1), R);
  x.a.next = {S};
  EXPECT_EQ(t.tickExactlyOnce(5.0), S);
  EXPECT_EQ(x.a.ticks, 51);
}

TEST(Repeat, RepeatsASuccessfulChildNumCyclesTimesAndStopsOnFailure) {
  Fixture x;
  Tree t = x.tree("<Repeat num_cycles=\"3\"><A/></Repeat>");
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 3);
  x.a.next = {S, F};
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.a.ticks, 5);
  x.a.next = {S, R, S};
  EXPECT_EQ(x.tick(t), R);  // RUNNING passes through; the count restarted after the failure
  EXPECT_EQ(x.tick(t), S);  // cycle 2 ended, cycle 3 ran within the same tick (the child had been RUNNING)
  EXPECT_EQ(x.a.ticks, 9);
}

TEST(Repeat, CountsCyclesAcrossTicksAndMinusOneIsForever) {
  Fixture x;
  Tree t = x.tree("<Repeat num_cycles=\"2\"><A/></Repeat>");
  x.a.next = {S, R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 3);

  Fixture y;
  Tree u = y.tree("<Repeat num_cycles=\"-1\"><A/></Repeat>");
  for (int i = 0; i < 20; ++i) EXPECT_EQ(u.tickExactlyOnce(i * 0.1), R);
  EXPECT_EQ(y.a.ticks, 20);
}

TEST(Timeout, FailsAndHaltsTheChildAfterMsecOfSimulatedTime) {
  Fixture x;
  Tree t = x.tree("<Timeout msec=\"500\"><A/></Timeout>");
  x.a.next = {R};
  EXPECT_EQ(t.tickOnce(1.0), R);  // started at 1.0 s
  EXPECT_EQ(t.tickOnce(1.2), R);
  EXPECT_EQ(t.tickOnce(1.499), R);
  EXPECT_EQ(t.tickOnce(1.5), F);  // 500 ms of tree time, however long the wall clock took
  EXPECT_EQ(x.a.halts, 1);
  EXPECT_EQ(t.root().children()[0]->status(), I);
  EXPECT_EQ(t.tickOnce(2.0), R);  // a new start
  x.a.next = {S};
  EXPECT_EQ(t.tickOnce(2.3), S);  // finished in time
  x.a.next = {R};
  EXPECT_EQ(t.tickOnce(2.4), R);
  EXPECT_EQ(t.tickOnce(2.8), R);  // measured from 2.4, not from 2.0
  EXPECT_EQ(t.tickOnce(100.0), F);
  EXPECT_EQ(x.a.starts, 3);
}

TEST(Leaves, ASyncActionReturningRunningBreaksItsContract) {
  Fixture x;
  Tree t = x.tree("<Liar/>");
  EXPECT_THROW(x.tick(t), std::logic_error);
}

// ---- Time, observer, paths --------------------------------------------------------------------------------

TEST(Tree, NodesReadTheTimeTheTreeIsTickedWith) {
  Fixture x;
  std::vector<double> seen;
  x.f.registerNodeType<Clock>("Clock", &seen);
  Tree t = x.tree("<Clock/>");
  t.tickOnce(12.5);
  t.tickOnce(12.502);
  EXPECT_EQ(seen, (std::vector<double>{12.5, 12.502}));
  EXPECT_EQ(t.now(), 12.502);
}

TEST(Tree, ObserverSeesEveryStatusChangeWithTheNodesPath) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><Sequence name="sag"><SubTree ID="Search"/><B name="grasp"/></Sequence></BehaviorTree>
      <BehaviorTree ID="Search"><Flag name="object_in_view"/></BehaviorTree>
    </root>)",
                         x.f);
  std::vector<std::string> events;
  t.setObserver([&](const TreeNode& n, Status, Status s) { events.push_back(n.fullPath() + ":" + toString(s)); });
  x.b.next = {R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  const std::vector<std::string> expected = {"sag:RUNNING",
                                             "Search::2:RUNNING",
                                             "Search::2/object_in_view:SUCCESS",
                                             "Search::2/object_in_view:IDLE",
                                             "Search::2:SUCCESS",
                                             "grasp:RUNNING",  // tick 1
                                             "grasp:SUCCESS",
                                             "Search::2:IDLE",
                                             "grasp:IDLE",
                                             "sag:SUCCESS",
                                             "sag:IDLE"};  // tick 2
  EXPECT_EQ(events, expected);
}

TEST(Tree, EveryNodeHasAUniquePathAndIdEvenWithTheSameName) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><Sequence><A name="go"/><SubTree ID="Sub"/><SubTree ID="Sub" name="again"/></Sequence></BehaviorTree>
      <BehaviorTree ID="Sub"><A name="go"/></BehaviorTree>
    </root>)",
                         x.f);
  std::vector<std::string> paths;
  std::set<int> uids;
  for (const auto& n : t.nodes()) {
    paths.push_back(n->fullPath());
    uids.insert(n->uid());
  }
  EXPECT_EQ(paths, (std::vector<std::string>{"Sequence::1", "go", "Sub::3", "Sub::3/go", "again", "again/go"}));
  EXPECT_EQ(uids.size(), 6u);
  EXPECT_EQ(t.nodes()[3]->name(), "go");
  EXPECT_EQ(t.nodes()[2]->kind(), NodeKind::SubTree);
}

// ---- Ports and the blackboard -----------------------------------------------------------------------------

TEST(Ports, LiteralsAreParsedToThePortTypeAndDefaultsFillTheRest) {
  Fixture x;
  Tree t = x.tree(R"(<Sequence>
      <Probe b="true" i="-3" d="0.25" s="hello" v="1;2;3"/>
      <Probe b="0" i="+7" v="0.5, -1, 2e3"/>
    </Sequence>)");
  EXPECT_EQ(x.tick(t), S);
  ASSERT_EQ(x.probed.size(), 2u);
  EXPECT_TRUE(x.probed[0].b);
  EXPECT_EQ(x.probed[0].i, -3);
  EXPECT_EQ(x.probed[0].d, 0.25);
  EXPECT_EQ(x.probed[0].s, "hello");
  EXPECT_EQ(x.probed[0].v, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(x.probed[1].b);
  EXPECT_EQ(x.probed[1].i, 7);
  EXPECT_EQ(x.probed[1].d, 1.5);                             // default
  EXPECT_EQ(x.probed[1].s, "none");                          // default
  EXPECT_EQ(x.probed[1].v, Eigen::Vector3d(0.5, -1, 2000));  // ',' accepted too
}

TEST(Ports, ABlackboardKeyIsReadWhenSetAndTheApplicationCanSetAndGetIt) {
  Fixture x;
  Tree t = x.tree("<Probe b=\"{ok}\" i=\"{n}\" d=\"{=}\" v=\"{target}\"/>");
  EXPECT_EQ(x.tick(t), F);  // getInput is false until the entries are set
  t.blackboard().set("ok", true);
  t.blackboard().set("n", 4);
  t.blackboard().set("d", 2);  // an int into a double entry
  t.blackboard().set("target", Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.probed.back().i, 4);
  EXPECT_EQ(x.probed.back().d, 2.0);  // "{=}": the key named like the port
  EXPECT_EQ(x.probed.back().v, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(t.blackboard().get<int>("n"), 4);
  EXPECT_EQ(t.blackboard().get<double>("n"), std::nullopt);  // another type
  EXPECT_EQ(t.blackboard().get<int>("nope"), std::nullopt);
  EXPECT_THROW(t.blackboard().set("target", 1.0), std::logic_error);  // the type was fixed by the port
}

TEST(Ports, OutputThenInputThroughTheBlackboard) {
  Fixture x;
  Tree t = x.tree(R"(<Sequence>
      <Reader in="{goal}"/>
    </Sequence>)");
  EXPECT_EQ(x.tick(t), F);  // nothing wrote {goal} yet

  Fixture y;
  Tree u = y.tree(R"(<Sequence>
      <Writer value="1;2;3" out="{goal}"/>
      <Reader in="{goal}" gain="2"/>
      <Counter count="{n}"/><Counter count="{n}"/>
    </Sequence>)");
  EXPECT_EQ(y.tick(u), S);
  ASSERT_EQ(y.read.size(), 1u);
  EXPECT_EQ(y.read[0], Eigen::Vector4d(1, 2, 3, 2));
  EXPECT_EQ(u.blackboard().get<Eigen::Vector3d>("goal"), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(u.blackboard().get<int>("n"), 2);  // a bidirectional port, twice
}

TEST(Ports, AnOutputPortWritesItsDefaultKeyUnlessRemapped) {
  Fixture x;
  Tree t = x.tree("<Sequence><Marker/><Marker mark=\"{other}\"/></Sequence>");
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(t.blackboard().get<int>("mark"), 7);
  EXPECT_EQ(t.blackboard().get<int>("other"), 7);
}

TEST(Ports, SubTreesRemapKeysTakeLiteralsAndAutoremap) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <Sequence>
          <Writer value="1;2;3" out="{target}"/>
          <SubTree ID="Use" in="{target}" gain="2.5"/>
          <SubTree ID="Use" _autoremap="true"/>
          <SubTree ID="Write"/>
        </Sequence>
      </BehaviorTree>
      <BehaviorTree ID="Use"><Reader in="{in}" gain="{gain}"/></BehaviorTree>
      <BehaviorTree ID="Write"><Writer value="7;8;9" out="{private}"/></BehaviorTree>
    </root>)",
                         x.f);
  t.blackboard().set("in", Eigen::Vector3d(4, 5, 6));  // what the auto-remapped SubTree reads
  t.blackboard().set("gain", 0.5);
  EXPECT_EQ(x.tick(t), S);
  ASSERT_EQ(x.read.size(), 2u);
  EXPECT_EQ(x.read[0], Eigen::Vector4d(1, 2, 3, 2.5));  // {target} remapped, "2.5" a literal parsed as double
  EXPECT_EQ(x.read[1], Eigen::Vector4d(4, 5, 6, 0.5));  // the parent's "in" and "gain"
  EXPECT_EQ(t.blackboard().get<Eigen::Vector3d>("private"), std::nullopt);  // a SubTree's own key stays inside
}

TEST(Ports, TreeNodesModelGivesSubTreePortsTheirDefaults) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><SubTree ID="Use" in="{p}"/></BehaviorTree>
      <BehaviorTree ID="Use"><Reader in="{in}" gain="{gain}"/></BehaviorTree>
      <TreeNodesModel>
        <SubTree ID="Use"><input_port name="in"/><input_port name="gain" default="3"/></SubTree>
        <Action ID="Reader"><input_port name="in" type="Eigen::Vector3d"/><input_port name="gain" type="double"/></Action>
      </TreeNodesModel>
    </root>)",
                         x.f);
  t.blackboard().set("p", Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.read.at(0)[3], 3.0);
}

// ---- v3 and v4 --------------------------------------------------------------------------------------------

namespace {
std::vector<std::string> run(const std::string& xml) {
  Fixture x;
  x.a.next = {R, F, R, S};
  x.b.next = {F, S};
  x.flag = false;
  Tree t = Tree::fromXml(xml, x.f);
  std::vector<std::string> log;
  t.setObserver([&](const TreeNode& n, Status, Status s) { log.push_back(n.fullPath() + ":" + toString(s)); });
  t.blackboard().set("target", Eigen::Vector3d(1, 2, 3));
  for (int i = 0; i < 6; ++i) {
    log.push_back(std::string("tick ") + toString(x.tick(t)));
    if (i == 2) x.flag = true;
  }
  for (const auto& r : x.read) log.push_back("read " + std::to_string(r[0]) + " gain " + std::to_string(r[3]));
  return log;
}
}  // namespace

TEST(Formats, TheSameTreeInV3AndV4BehavesTheSame) {
  const std::vector<std::string> v4_log = run(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <SequenceWithMemory name="sag">
          <Parallel name="search" success_count="1" failure_count="2"><Flag name="seen"/><A name="look"/></Parallel>
          <SubTree ID="Approach" name="approach" goal="{target}"/>
          <SubTree ID="Shared" name="shared" _autoremap="true"/>
          <RetryUntilSuccessful num_attempts="2"><B name="grasp"/></RetryUntilSuccessful>
        </SequenceWithMemory>
      </BehaviorTree>
      <BehaviorTree ID="Approach"><Reader in="{goal}"/></BehaviorTree>
      <BehaviorTree ID="Shared"><Reader in="{target}"/></BehaviorTree>
    </root>)");
  const std::vector<std::string> v3_log = run(R"(<root main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <SequenceStar name="sag">
          <Parallel name="search" success_threshold="1" failure_threshold="2">
            <Condition ID="Flag" name="seen"/><Action ID="A" name="look"/>
          </Parallel>
          <SubTree ID="Approach" name="approach" goal="target"/>
          <SubTree ID="Shared" name="shared" __shared_blackboard="true"/>
          <Decorator ID="RetryUntilSuccessful" num_attempts="2"><Action ID="B" name="grasp"/></Decorator>
        </SequenceStar>
      </BehaviorTree>
      <BehaviorTree ID="Approach"><Action ID="Reader" in="{goal}"/></BehaviorTree>
      <BehaviorTree ID="Shared"><Action ID="Reader" in="{target}"/></BehaviorTree>
    </root>)");
  EXPECT_EQ(v3_log, v4_log);
  const std::vector<std::string> ticks = {"tick RUNNING", "tick FAILURE", "tick RUNNING",
                                          "tick SUCCESS", "tick SUCCESS", "tick SUCCESS"};
  std::vector<std::string> got;
  std::copy_if(v4_log.begin(), v4_log.end(), std::back_inserter(got),
               [](const std::string& l) { return l.rfind("tick", 0) == 0; });
  EXPECT_EQ(got, ticks);
  EXPECT_EQ(v4_log.back(), "read 1.000000 gain 1.000000");
}

TEST(Formats, V3SubTreePlusRemapsTakesLiteralsAndAutoremapsLikeV4SubTree) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <Sequence>
          <SubTreePlus ID="Use" in="{target}" gain="2.5"/>
          <SubTreePlus ID="Use" __autoremap="true"/>
        </Sequence>
      </BehaviorTree>
      <BehaviorTree ID="Use"><Action ID="Reader" in="{in}" gain="{gain}"/></BehaviorTree>
    </root>)",
                         x.f);
  t.blackboard().set("target", Eigen::Vector3d(1, 2, 3));
  t.blackboard().set("in", Eigen::Vector3d(4, 5, 6));
  t.blackboard().set("gain", 0.5);
  EXPECT_EQ(x.tick(t), S);
  ASSERT_EQ(x.read.size(), 2u);
  EXPECT_EQ(x.read[0], Eigen::Vector4d(1, 2, 3, 2.5));
  EXPECT_EQ(x.read[1], Eigen::Vector4d(4, 5, 6, 0.5));
}

TEST(Formats, MainTreeMayBeOmittedWhenThereIsOnlyOne) {
  Fixture x;
  Tree t =
      Tree::fromXml("<root BTCPP_format=\"4\"><BehaviorTree ID=\"Only\"><AlwaysSuccess/></BehaviorTree></root>", x.f);
  EXPECT_EQ(x.tick(t), S);
  Tree u = Tree::fromXml("<root><BehaviorTree ID=\"Only\"><AlwaysFailure/></BehaviorTree></root>", x.f);
  EXPECT_EQ(x.tick(u), F);
}

// ---- Bad files --------------------------------------------------------------------------------------------

TEST(BadFiles, NameTheFileTheLineAndTheNode) {
  Fixture x;
  auto has = [&](const std::string& xml, const std::string& expected) {
    const std::string m = message(x.f, xml);
    EXPECT_NE(m.find(expected), std::string::npos) << "message: " << m << "\nexpected: " << expected;
  };
  has(v4("<Nope name=\"x\"/>"), "bad.xml:3: node 'x' (Nope): unknown node ID 'Nope'");
  has(v4("<!-- run it with --set -->\n<Probe name=\"p\"/>"),
      "bad.xml:3: malformed XML: '--' inside a comment (XML 1.0 forbids it; strict parsers reject the file)");
  has(v4("<Sequence>\n<Probe name=\"p\" i=\"1\" v=\"1;2;3\"/>\n</Sequence>"),
      "bad.xml:4: node 'p' (Probe): missing required port 'b'");
  has(v4("<Probe name=\"p\" b=\"1\" i=\"1\" v=\"1;2;3\" speed=\"2\"/>"),
      "bad.xml:3: node 'p' (Probe): attribute 'speed' is not a port of Probe (its ports: b d i s v)");
  has(v4("<Probe name=\"p\" b=\"1\" i=\"1\" v=\"1;2;3\" d=\"abc\"/>"),
      "bad.xml:3: node 'p' (Probe): port 'd': 'abc' is not a double");
  has(v4("<Probe name=\"p\" b=\"1\" i=\"1.5\" v=\"1;2;3\"/>"),
      "bad.xml:3: node 'p' (Probe): port 'i': '1.5' is not an int");
  has(v4("<Probe name=\"p\" b=\"yes\" i=\"1\" v=\"1;2;3\"/>"),
      "bad.xml:3: node 'p' (Probe): port 'b': 'yes' is not a bool");
  has(v4("<Probe name=\"p\" b=\"1\" i=\"1\" v=\"1;2\"/>"), "port 'v': '1;2' is not an Eigen::Vector3d");
  has(v4("<Sequence>\n<Probe>\n</Sequence>"), "bad.xml:4: malformed XML: Error=XML_ERROR_MISMATCHED_ELEMENT");
  has("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"A\"><AlwaysSuccess/></BehaviorTree>\n"
      "<BehaviorTree ID=\"B\"><AlwaysSuccess/></BehaviorTree>\n</root>",
      "bad.xml:1: several <BehaviorTree>s and no main_tree_to_execute");
  has("<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n<BehaviorTree "
      "ID=\"A\"><AlwaysSuccess/></BehaviorTree>\n</root>",
      "bad.xml:1: main_tree_to_execute=\"Main\": no <BehaviorTree ID=\"Main\">");
  has(v4("<Sequence>\n<SubTree ID=\"Nowhere\" name=\"s\"/>\n</Sequence>"),
      "bad.xml:4: node 's' (SubTree Nowhere): unknown SubTree ID 'Nowhere'");
  has(v4("<Inverter name=\"inv\"><A/><B/></Inverter>"),
      "bad.xml:3: node 'inv' (Inverter): a decorator needs exactly one child, not 2");
  has(v4("<Inverter name=\"inv\"/>"), "bad.xml:3: node 'inv' (Inverter): a decorator needs exactly one child, not 0");
  has(v4("<A name=\"a\"><B/></A>"), "bad.xml:3: node 'a' (A): a leaf node cannot have children");
  has(v4("<Sequence name=\"s\"/>"), "bad.xml:3: node 's' (Sequence): a control node needs at least one child");
  has(v4("<Sequence>\n<SubTree ID=\"T\" name=\"again\"/>\n</Sequence>"),
      "bad.xml:4: node 'again' (SubTree T): recursive SubTree: T -> T");
  has("<root BTCPP_format=\"4\" main_tree_to_execute=\"A\">\n<BehaviorTree ID=\"A\"><SubTree "
      "ID=\"B\"/></BehaviorTree>\n"
      "<BehaviorTree ID=\"B\"><SubTree ID=\"A\" name=\"back\"/></BehaviorTree>\n</root>",
      "bad.xml:3: node 'back' (SubTree A): recursive SubTree: A -> B -> A");
  has(v4("<Sequence>\n<Writer name=\"w\" value=\"1;2;3\" out=\"{x}\"/>\n<Counter name=\"c\" "
         "count=\"{x}\"/>\n</Sequence>"),
      "bad.xml:5: node 'c' (Counter): port 'count' is int but blackboard entry {x} is already Eigen::Vector3d");
  has(v4("<Writer name=\"w\" value=\"1;2;3\" out=\"here\"/>"),
      "bad.xml:3: node 'w' (Writer): output port 'out' needs a {key}");
  has("<root BTCPP_format=\"4\" main_tree_to_execute=\"M\">\n<BehaviorTree ID=\"M\"><SubTree ID=\"U\" in=\"{p}\" "
      "gain=\"fast\"/></BehaviorTree>\n"
      "<BehaviorTree ID=\"U\">\n<Reader name=\"r\" in=\"{in}\" gain=\"{gain}\"/>\n</BehaviorTree>\n</root>",
      "bad.xml:2: SubTree port 'gain': 'fast' is not a double (as node 'r' (Reader): port 'gain' at line 4 reads it)");
  has("<root BTCPP_format=\"4\" main_tree_to_execute=\"M\">\n<BehaviorTree ID=\"M\"><AlwaysSuccess/></BehaviorTree>\n"
      "<BehaviorTree ID=\"Unused\">\n<Nope name=\"n\"/>\n</BehaviorTree>\n</root>",
      "bad.xml:4: node 'n' (Nope): unknown node ID");  // trees the main one does not use are checked too
  has("<root BTCPP_format=\"5\"><BehaviorTree><AlwaysSuccess/></BehaviorTree></root>", "bad.xml:1: BTCPP_format=\"5\"");
  has("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\"><AlwaysSuccess/></BehaviorTree>\n<TreeNodesModel>\n"
      "<Action ID=\"Ghost\"/>\n</TreeNodesModel>\n</root>",
      "bad.xml:4: <TreeNodesModel>: node 'Ghost' is not registered");
  has("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\"><AlwaysSuccess/></BehaviorTree>\n<TreeNodesModel>\n"
      "<Action ID=\"Reader\"><input_port name=\"in\"/></Action>\n</TreeNodesModel>\n</root>",
      "bad.xml:4: <TreeNodesModel>: node 'Reader' lacks its port 'gain'");
  has("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\"><AlwaysSuccess/></BehaviorTree>\n<TreeNodesModel>\n"
      "<Condition ID=\"Reader\"/>\n</TreeNodesModel>\n</root>",
      "bad.xml:4: <TreeNodesModel>: node 'Reader' is declared a Condition but registered as Action");
}

TEST(BadFiles, FromFileNamesThePath) {
  Fixture x;
  const std::string path = sag::test::scratchPath("bt_bad.xml");
  std::ofstream(path) << v4("<Sequence>\n<Nope/>\n</Sequence>");
  try {
    Tree::fromFile(path, x.f);
    ADD_FAILURE() << "no error";
  } catch (const sag::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":4: node 'Nope' (Nope): unknown node ID", 0), 0u) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW(Tree::fromFile("/nonexistent/tree.xml", x.f), sag::InputError);
}

// Found while fuzzing (tests/fuzz/corpus/tree_xml/regress-*): a file that expands to millions of nodes (it took
// 30 s and 4.6 GB before), nesting beyond the loader's bound, tunings that the tree types otherwise.
TEST(BadFiles, ExpansionAndNestingAreBounded) {
  Fixture x;
  std::string trees;
  for (int i = 0; i < 10; ++i) {  // each tree uses the next one 6 times: 6^9 nodes
    std::string body = "<AlwaysSuccess/>";
    if (i < 9) {
      body = "<Sequence>";
      for (int k = 0; k < 6; ++k) body += "<SubTree ID=\"T" + std::to_string(i + 1) + "\"/>";
      body += "</Sequence>";
    }
    trees += "<BehaviorTree ID=\"T" + std::to_string(i) + "\">" + body + "</BehaviorTree>\n";
  }
  const std::string m = message(x.f, "<root BTCPP_format=\"4\" main_tree_to_execute=\"T0\">\n" + trees + "</root>");
  EXPECT_NE(m.find("more than 10000 nodes with every SubTree expanded"), std::string::npos) << m;
  std::string chain;
  for (int i = 0; i < 300; ++i) {
    chain += "<BehaviorTree ID=\"C" + std::to_string(i) + "\">" +
             (i == 299 ? std::string("<AlwaysSuccess/>") : "<SubTree ID=\"C" + std::to_string(i + 1) + "\"/>") +
             "</BehaviorTree>\n";
  }
  const std::string n = message(x.f, "<root BTCPP_format=\"4\" main_tree_to_execute=\"C0\">\n" + chain + "</root>");
  EXPECT_NE(n.find("bad.xml:258: nodes nested more than 256 deep"), std::string::npos) << n;
}

TEST(BadFiles, SagTuningsOfAnotherTypeNameTheNode) {
  Factory f;
  sag::behavior::registerSagNodesForTools(f);
  auto tuningError = [&](const std::string& body) {
    try {
      Tree t = f.createTreeFromText(v4(body), "bad.xml");
      sag::behavior::setSagTunings(t, sag::behavior::SagParams{}, "bad.xml");
    } catch (const sag::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(tuningError("<WristCircle to=\"{attempts}\"/>"),
            "bad.xml:3: node 'WristCircle' (WristCircle): port 'to' makes {attempts} std::string, but the scenario's "
            "sag.attempts sets it as int");
  EXPECT_EQ(tuningError("<RetryUntilSuccessful num_attempts=\"{stop_depth_m}\">"
                        "<AlwaysSuccess/></RetryUntilSuccessful>"),
            "bad.xml:3: node 'RetryUntilSuccessful' (RetryUntilSuccessful): port 'num_attempts' makes {stop_depth_m} "
            "int, but the scenario's sag.stop_depth_m sets it as double");
  EXPECT_EQ(tuningError("<Sequence><ObjectConfirmed frames=\"{confirm_frames}\"/>"
                        "<RetryUntilSuccessful num_attempts=\"{attempts}\"><AlwaysSuccess/></RetryUntilSuccessful>"
                        "</Sequence>"),
            "no error");
}

// ---- Tools ------------------------------------------------------------------------------------------------

TEST(Tools, OutlineShowsOneLinePerNodeWithItsPortsAndExpandedSubTrees) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <Sequence name="sag">
          <Timeout msec="2000"><Reader name="look" in="{target}"/></Timeout>
          <SubTree ID="Use" name="use" in="{target}" gain="2"/>
        </Sequence>
      </BehaviorTree>
      <BehaviorTree ID="Use"><Reader in="{in}" gain="{gain}"/></BehaviorTree>
    </root>)",
                         x.f);
  EXPECT_EQ(t.outline(),
            "Sequence \"sag\"\n"
            "  Timeout \"Timeout\" msec=2000\n"
            "    Reader \"look\" gain=1 in={target}\n"
            "  SubTree[Use] \"use\" gain=2 in={target}\n"
            "    Reader \"Reader\" gain={gain} in={in}\n");
}

TEST(Tools, TreeNodesModelListsTheRegisteredNodesForGroot2) {
  Factory f;
  f.registerNodeType<Writer>("Writer");
  f.registerNodeType<Counter>("Counter");
  bool flag = true;
  int ticks = 0;
  f.registerNodeType<Flag>("Flag", &flag, &ticks);
  EXPECT_EQ(f.treeNodesModelXml(),
            "<root BTCPP_format=\"4\">\n"
            "    <TreeNodesModel>\n"
            "        <Action ID=\"Counter\">\n"
            "            <inout_port name=\"count\" type=\"int\">incremented every tick</inout_port>\n"
            "        </Action>\n"
            "        <Condition ID=\"Flag\"/>\n"
            "        <Action ID=\"Writer\">\n"
            "            <output_port name=\"out\" type=\"Eigen::Vector3d\">where value goes</output_port>\n"
            "            <input_port name=\"value\" type=\"Eigen::Vector3d\"/>\n"
            "        </Action>\n"
            "    </TreeNodesModel>\n"
            "</root>\n");
  // and a file that carries it loads
  Fixture x;
  const std::string model = f.treeNodesModelXml();
  const std::string body =
      model.substr(model.find("<TreeNodesModel>"), model.find("</root>") - model.find("<TreeNodesModel>"));
  Tree t = Tree::fromXml(
      "<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Counter count=\"{n}\"/></BehaviorTree>" + body + "</root>",
      x.f);
  EXPECT_EQ(x.tick(t), S);
}

// ---- Real time --------------------------------------------------------------------------------------------

TEST(RealTime, TickingATreeWithPortsDoesNotAllocate) {
  Fixture x;
  Tree t = Tree::fromXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <ReactiveSequence>
          <Flag/>
          <Parallel success_count="-1">
            <Sequence>
              <Writer value="1;2;3" out="{goal}"/>
              <SubTree ID="Use" in="{goal}" gain="{gain}"/>
              <Counter count="{n}"/>
            </Sequence>
            <Inverter><AlwaysFailure/></Inverter>
          </Parallel>
          <Timeout msec="{limit}"><RetryUntilSuccessful num_attempts="3"><A/></RetryUntilSuccessful></Timeout>
        </ReactiveSequence>
      </BehaviorTree>
      <BehaviorTree ID="Use"><Reader in="{in}" gain="{gain}"/></BehaviorTree>
    </root>)",
                         x.f);
  x.a.next = {R};
  x.read.reserve(1000);
  t.blackboard().set("limit", 100000);
  t.blackboard().set("gain", 0.0);
  int events = 0;
  t.setObserver([&events](const TreeNode&, Status, Status) { ++events; });
  long allocations = 0;
  {
    AllocationScope scope;
    for (int i = 0; i < 200; ++i) {
      t.blackboard().set("gain", 0.01 * i);
      t.tickOnce(0.002 * i);
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
  std::vector<std::string> sink;  // the counter does count
  {
    AllocationScope scope;
    sink.emplace_back(100, 'x');
    EXPECT_GT(scope.count(), 0);
  }
  EXPECT_EQ(x.read.size(), 200u);
  EXPECT_EQ(t.blackboard().get<int>("n"), 200);
  EXPECT_GT(events, 200);
}
