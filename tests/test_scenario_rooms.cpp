// The SAG in generated rooms (issue 27), end to end on the estimated state: a chair in the way is walked round (the
// paper's straight walk, navigation.enabled=false, runs into it); a wall that hides the target sends the Search to
// a place that sees behind it; a person standing between the robot and the target is waited for, not taken for a
// loss; on an open floor the walk is the paper's. Each run is graded by summary.json as `sag run` writes it.
#include <gtest/gtest.h>

#include "support/pipeline.h"

using namespace sag;

namespace {

nlohmann::json room(const std::string& category, int seed, std::vector<std::string> sets = {}) {
  sets.push_back("scene.category=" + category);
  sets.push_back("scenario.seed=" + std::to_string(seed));
  return test::runSummary("sag-room", sets);
}

void expectGraspedWithoutCollision(const nlohmann::json& j) {
  EXPECT_TRUE(j["success"].get<bool>()) << j["behaviour"].dump() << j["checks"].dump();
  EXPECT_TRUE(j["checks"]["grasped"].get<bool>());
  EXPECT_EQ(j["contacts"]["robot_obstacle"], 0) << j["contacts"].dump();
}

}  // namespace

// obstacle-1: a chair 1.3 m ahead, the target 3.3 m away on a stool. The path round it is walked (planned once,
// replanned on the way), nothing is touched, the target grasped. With the paper's straight walk the robot's legs
// run into the chair within 20 s.
TEST(Rooms, AChairInTheWayIsWalkedRound) {
  const nlohmann::json j = room("obstacle", 1);
  expectGraspedWithoutCollision(j);
  const nlohmann::json& nav = j["metrics"]["navigation"];
  EXPECT_GE(nav["path_walks"].get<int>(), 1) << nav.dump();
  EXPECT_GT(nav["path_planned_m"].get<double>(), 1.0) << nav.dump();
  EXPECT_GT(nav["plans"].get<int>(), 3) << nav.dump();
  EXPECT_EQ(nav["vantage_walks"], 0) << nav.dump();
  const nlohmann::json straight = room("obstacle", 1, {"navigation.enabled=false", "scenario.duration_s=20"});
  EXPECT_GT(straight["contacts"]["robot_obstacle"].get<int>(), 0) << straight["contacts"].dump();
  EXPECT_FALSE(straight["checks"]["no_collision"].get<bool>());
}

// obstacle-3: a 1-1.5 m wall hides the target from the start; the Search's two scans find nothing, the robot walks
// to a place beside the wall, finds the target there, walks round the wall and grasps it.
TEST(Rooms, AWallThatHidesTheTargetSendsTheSearchBesideIt) {
  const nlohmann::json j = room("obstacle", 3);
  expectGraspedWithoutCollision(j);
  EXPECT_GE(j["metrics"]["navigation"]["vantage_walks"].get<int>(), 1) << j["metrics"]["navigation"].dump();
  EXPECT_GT(j["metrics"]["time_to_detect_s"].get<double>(), 40.0);  // after the scans from the start
}

// obstacle-7: a person stands between the robot and the target, which the robot sees past them, then loses behind
// them as it turns. The map has the person on the line of sight, so the Approach waits (occluded_s) instead of
// starting over, walks round them and grasps.
TEST(Rooms, ATargetBehindAPersonIsWaitedForNotLost) {
  const nlohmann::json j = room("obstacle", 7);
  expectGraspedWithoutCollision(j);
  EXPECT_EQ(j["metrics"]["object_losses"].get<int>(), 0);  // behind the person it is waited for, not lost
  // The Z1's camera, 0.2 m lower, turning at its 0.2 rad/s, keeps the target in view past the person: nothing to
  // wait for there (measured: no occlusion wait, no loss).
  if (!test::testRobot().empty()) return;
  EXPECT_GE(j["metrics"]["navigation"]["occlusion_waits"].get<int>(), 1) << j["metrics"]["navigation"].dump();
}

// open-1: nothing in the way: the Approach's path is the straight line, so FollowPath ends at once and the walk is
// the paper's.
TEST(Rooms, OnAnOpenFloorTheWalkIsThePapers) {
  const nlohmann::json j = room("open", 1);
  expectGraspedWithoutCollision(j);
  EXPECT_EQ(j["metrics"]["navigation"]["path_walks"], 0) << j["metrics"]["navigation"].dump();
  EXPECT_GE(j["metrics"]["navigation"]["plans"].get<int>(), 1);
}

// lying-4000: the bottle lies on its side on a stool. The depth detector takes it for the target from its shape
// (the paper's colour detector, whose size check is an upright cylinder's, does not), and the grasp closes across
// its axis from above; the gripper's status says gripped, the simulator's pads hold it lifted.
TEST(Rooms, ALyingBottleIsGraspedAcrossItsAxis) {
  const nlohmann::json j = room("lying", 4000);  // sag-room's detector: depth
  expectGraspedWithoutCollision(j);
  EXPECT_GE(j["metrics"]["lying_grasps"].get<int>(), 1) << j["metrics"].dump();
  EXPECT_EQ(j["metrics"]["grasp_attempts"], j["metrics"]["lying_grasps"]);
}
