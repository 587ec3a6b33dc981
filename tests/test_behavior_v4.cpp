// The rest of BehaviorTree.CPP v4's built-in nodes (behavior/bt_nodes_v4.cpp: IfThenElse, WhileDoElse,
// Switch2..6, Sleep, Delay, RunOnce, SetBlackboard), SKIPPED through the controls, and <include path> against
// BT.CPP v4's semantics (src/controls/if_then_else_node.cpp, while_do_else_node.cpp, switch_node.h,
// actions/sleep_node.cpp, decorators/delay_node.cpp, run_once_node.h, actions/set_blackboard_node.h,
// xml_parsing.cpp's loadDocImpl).
#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/config.h"
#include "robot/behavior/bt.h"

using namespace sag::behavior;

namespace {

constexpr Status I = Status::Idle, R = Status::Running, S = Status::Success, F = Status::Failure,
                 K = Status::Skipped;

// A leaf that returns scripted statuses (the last one repeats) and counts what happened to it.
struct Script {
  std::deque<Status> next;
  int ticks = 0, starts = 0, halts = 0;
  Status last = S;
};
class Leaf : public StatefulActionNode {
 public:
  Leaf(const std::string& n, const NodeConfig& c, Script* s) : StatefulActionNode(n, c), s_(s) {}

 protected:
  Status onStart() override {
    ++s_->starts;
    return pop();
  }
  Status onRunning() override { return pop(); }
  void onHalted() override { ++s_->halts; }

 private:
  Status pop() {
    ++s_->ticks;
    if (!s_->next.empty()) {
      s_->last = s_->next.front();
      s_->next.pop_front();
    }
    return s_->last;
  }
  Script* s_;
};

// A condition that reads a scripted list of answers (the last one repeats).
class Check : public ConditionNode {
 public:
  Check(const std::string& n, const NodeConfig& c, Script* s) : ConditionNode(n, c), s_(s) {}

 protected:
  Status tick() override {
    ++s_->ticks;
    if (!s_->next.empty()) {
      s_->last = s_->next.front();
      s_->next.pop_front();
    }
    return s_->last;
  }

 private:
  Script* s_;
};

// Reads {x} as a double.
class ReadX : public SyncActionNode {
 public:
  ReadX(const std::string& n, const NodeConfig& c, double* out) : SyncActionNode(n, c), out_(out) {}
  static PortsList providedPorts() { return {InputPort<double>("x", "a value")}; }

 protected:
  Status tick() override { return getInput("x", *out_) ? S : F; }

 private:
  double* out_;
};

struct Fixture {
  Factory f;
  Script a, b, c, cond;
  double x = 0;
  double t = 0;
  Fixture() {
    f.registerNodeType<Leaf>("A", &a);
    f.registerNodeType<Leaf>("B", &b);
    f.registerNodeType<Leaf>("C", &c);
    f.registerNodeType<Leaf>("Cond", &cond);
    f.registerNodeType<Check>("Check", &cond);
    f.registerNodeType<ReadX>("ReadX", &x);
  }
  Tree tree(const std::string& body) {
    return Tree::fromXml("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\">" + body + "</BehaviorTree></root>", f);
  }
  Status tick(Tree& tree) { return tree.tickOnce(t += 0.1); }
};

std::string message(const Factory& f, const std::string& xml, const std::string& source = "bad.xml") {
  try {
    Tree::fromXml(xml, f, source);
  } catch (const sag::InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(IfThenElse, TheConditionPicksTheBranchAndIsNotReTickedWhileItRuns) {
  Fixture x;
  Tree t = x.tree("<IfThenElse><Cond/><A/><B/></IfThenElse>");
  x.cond.next = {S};
  x.a.next = {R, R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.cond.ticks, 1);  // not reactive
  EXPECT_EQ(x.b.ticks, 0);
  x.cond.next = {F};
  x.b.next = {F};
  EXPECT_EQ(x.tick(t), F);  // the else branch's status
  EXPECT_EQ(x.b.ticks, 1);
  Tree two = x.tree("<IfThenElse><Cond/><A/></IfThenElse>");
  x.cond.next = {F};
  EXPECT_EQ(x.tick(two), F);  // no else: FAILURE
  Tree one = x.tree("<IfThenElse><Cond/></IfThenElse>");
  EXPECT_THROW(x.tick(one), std::logic_error);
}

TEST(WhileDoElse, TheConditionEveryTickHaltsTheOtherBranch) {
  Fixture x;
  Tree t = x.tree("<WhileDoElse><Check/><A/><B/></WhileDoElse>");
  x.cond.next = {S, S, F};
  x.a.next = {R};
  x.b.next = {R};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), R);  // the condition failed: A halted, B runs
  EXPECT_EQ(x.cond.ticks, 3);
  EXPECT_EQ(x.a.halts, 1);
  EXPECT_EQ(x.b.starts, 1);
  Tree two = x.tree("<WhileDoElse><Check/><A/></WhileDoElse>");
  x.cond.next = {F};
  EXPECT_EQ(x.tick(two), F);
}

TEST(Switch, TheMatchingCaseRunsAndAChangedVariableHaltsIt) {
  Fixture x;
  Tree t = x.tree(
      "<Sequence><SetBlackboard value=\"left\" output_key=\"side\"/>"
      "<Switch2 variable=\"{side}\" case_1=\"left\" case_2=\"right\"><A/><B/><C/></Switch2></Sequence>");
  x.a.next = {R};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.a.starts, 1);
  Tree u = x.tree("<Switch2 variable=\"{side}\" case_1=\"left\" case_2=\"right\"><A/><B/><C/></Switch2>");
  u.blackboard().set<std::string>("side", "left");
  x.a = Script{{R}};
  EXPECT_EQ(x.tick(u), R);
  u.blackboard().set<std::string>("side", "nowhere");  // the default: A halted, C ticked
  x.c.next = {S};
  EXPECT_EQ(x.tick(u), S);
  EXPECT_EQ(x.a.halts, 1);
  EXPECT_EQ(x.c.ticks, 1);
  // A number compares as a number (BT.CPP converts the case to the variable's type).
  Tree n = x.tree("<Switch3 variable=\"{n}\" case_1=\"1\" case_2=\"2.0\" case_3=\"3\"><A/><B/><C/><A/></Switch3>");
  n.blackboard().set<double>("n", 2.0);
  x.b = Script{{S}};
  EXPECT_EQ(x.tick(n), S);
  EXPECT_EQ(x.b.ticks, 1);
  Tree bad = x.tree("<Switch2 variable=\"x\" case_1=\"x\" case_2=\"y\"><A/><B/></Switch2>");  // 2 cases: 3 children
  EXPECT_THROW(x.tick(bad), std::logic_error);
}

TEST(Sleep, RunsForMsecOfTheTreesTime) {
  Fixture x;
  Tree t = x.tree("<Sequence><Sleep msec=\"250\"/><A/></Sequence>");
  EXPECT_EQ(t.tickOnce(1.0), R);
  EXPECT_EQ(t.tickOnce(1.249), R);
  EXPECT_EQ(x.a.ticks, 0);
  EXPECT_EQ(t.tickOnce(1.25), S);  // then A, in the same tick
  EXPECT_EQ(x.a.ticks, 1);
  Tree zero = x.tree("<Sleep msec=\"0\"/>");
  EXPECT_EQ(x.tick(zero), S);
}

TEST(Delay, TicksItsChildAfterDelayMsecAndRestartsTheDelayAfterIt) {
  Fixture x;
  Tree t = x.tree("<Delay delay_msec=\"100\"><A/></Delay>");
  x.a.next = {R, S};
  EXPECT_EQ(t.tickOnce(2.0), R);
  EXPECT_EQ(t.tickOnce(2.05), R);
  EXPECT_EQ(x.a.ticks, 0);
  EXPECT_EQ(t.tickOnce(2.1), R);
  EXPECT_EQ(t.tickOnce(2.15), S);
  EXPECT_EQ(x.a.ticks, 2);
  EXPECT_EQ(t.tickOnce(3.0), R);  // a new delay
  EXPECT_EQ(x.a.ticks, 2);
}

TEST(RunOnce, RunsItsChildOnceThenIsSkippedByTheSequence) {
  Fixture x;
  Tree t = x.tree("<Sequence><RunOnce><A/></RunOnce><B/></Sequence>");
  x.a.next = {R, S};
  EXPECT_EQ(x.tick(t), R);
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.tick(t), S);  // A skipped: only B
  EXPECT_EQ(x.a.ticks, 2);
  EXPECT_EQ(x.b.ticks, 2);
  Tree again = x.tree("<RunOnce then_skip=\"false\"><C/></RunOnce>");
  x.c.next = {F, S};
  EXPECT_EQ(x.tick(again), F);
  EXPECT_EQ(x.tick(again), F);  // the same status again, the child not ticked
  EXPECT_EQ(x.c.ticks, 1);
  // Every child skipped: the control is SKIPPED (BT.CPP v4); a Fallback then tries the next.
  Tree all = x.tree("<Fallback><Sequence><RunOnce><AlwaysSuccess/></RunOnce></Sequence><AlwaysFailure/></Fallback>");
  EXPECT_EQ(x.tick(all), S);
  EXPECT_EQ(x.tick(all), F);  // the Sequence skipped, AlwaysFailure decides
  Tree react = x.tree("<ReactiveSequence><RunOnce><AlwaysSuccess/></RunOnce><RunOnce><AlwaysSuccess/></RunOnce></ReactiveSequence>");
  EXPECT_EQ(x.tick(react), S);
  EXPECT_EQ(x.tick(react), K);
}

TEST(SetBlackboard, WritesALiteralOrCopiesAnEntryWithItsType) {
  Fixture x;
  Tree t = x.tree("<Sequence><ReadX x=\"{x}\"/></Sequence>");  // {x} typed double by ReadX
  EXPECT_EQ(x.tick(t), F);                                      // not set yet
  Tree u = x.tree("<Sequence><SetBlackboard value=\"2.5\" output_key=\"x\"/><ReadX x=\"{x}\"/>"
                  "<SetBlackboard value=\"{x}\" output_key=\"{y}\"/></Sequence>");
  EXPECT_EQ(x.tick(u), S);
  EXPECT_DOUBLE_EQ(x.x, 2.5);
  EXPECT_EQ(u.blackboard().get<double>("y"), 2.5);  // copied as a double
  Tree bad = x.tree("<Sequence><SetBlackboard value=\"two\" output_key=\"x\"/><ReadX x=\"{x}\"/></Sequence>");
  EXPECT_EQ(x.tick(bad), F);  // "two" is not a double
  EXPECT_EQ(x.tick(bad), F);
}

TEST(Include, LoadsTheTreesOfAFileRelativeToTheIncludingOne) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "sag_test_include" / "sub";
  fs::create_directories(dir);
  std::ofstream(dir / "leaf.xml") << "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Leaf\"><A/></BehaviorTree>\n</root>\n";
  std::ofstream(dir.parent_path() / "main.xml")
      << "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n<include path=\"sub/leaf.xml\"/>\n"
         "<BehaviorTree ID=\"Main\"><SubTree ID=\"Leaf\"/></BehaviorTree>\n</root>\n";
  Fixture x;
  Tree t = x.f.createTreeFromFile((dir.parent_path() / "main.xml").string());
  x.a.next = {S};
  EXPECT_EQ(x.tick(t), S);
  EXPECT_EQ(x.a.ticks, 1);
  // Errors name the included file and its line.
  std::ofstream(dir / "broken.xml") << "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"B\">\n<Nope/></BehaviorTree>\n</root>\n";
  const std::string src = (dir.parent_path() / "main2.xml").string();
  const std::string e = message(x.f,
                                "<root BTCPP_format=\"4\" main_tree_to_execute=\"B\"><include path=\"sub/broken.xml\"/>"
                                "</root>",
                                src);
  EXPECT_NE(e.find("broken.xml:3"), std::string::npos) << e;
  EXPECT_NE(message(x.f, "<root BTCPP_format=\"4\"><include path=\"nowhere.xml\"/><BehaviorTree ID=\"T\"><A/></BehaviorTree></root>",
                    src)
                .find("no such file"),
            std::string::npos);
  std::ofstream(dir / "self.xml") << "<root BTCPP_format=\"4\"><include path=\"self.xml\"/></root>\n";
  EXPECT_NE(message(x.f, "<root BTCPP_format=\"4\"><include path=\"sub/self.xml\"/></root>", src).find("included twice"),
            std::string::npos);
}

TEST(Skipped, PassesThroughDecoratorsAndIsNotAnEnd) {
  Fixture x;
  Tree t = x.tree("<Inverter><RunOnce><AlwaysSuccess/></RunOnce></Inverter>");
  EXPECT_EQ(x.tick(t), F);
  EXPECT_EQ(x.tick(t), K);
  EXPECT_EQ(x.tick(t), K);
  EXPECT_EQ(t.root().status(), K);
  (void)I;
}
