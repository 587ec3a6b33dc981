// Search, Approach and Grasp through the real pipeline (physics, rendered camera, colour segmentation, the
// behaviour tree of config/trees/sag.xml), each phase on its own (behaviour.main_tree) and end to end.
// The robot starts at the origin facing +x; placements are (distance, bearing) of the bottle on its stool.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "support/pipeline.h"

using namespace sag;

namespace {

// --set keys that put the stool and the bottle (on its seat) at `dist` m and `bearing_deg` from the robot.
std::vector<std::string> placeBottle(double dist, double bearing_deg) {
  const double a = bearing_deg * M_PI / 180.0;
  const double x = dist * std::cos(a), y = dist * std::sin(a);
  return {"objects.stool_position=[" + std::to_string(x) + "," + std::to_string(y) + "]",
          "objects.bottle_position=[" + std::to_string(x) + "," + std::to_string(y) + ",0.60]"};
}

struct Placement {
  double dist, bearing_deg;
};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

using test::countEvents;

// When each node of `names` first turned `to` (events.jsonl's "bt" transitions; -1: never). A name matches the
// node's own name in its path ("LiftObject" in "Grasp::51/LiftObject::73", "Hold" in "Hold").
std::vector<double> firstTransition(const nlohmann::json& summary, const std::vector<std::string>& names,
                                    const std::string& to) {
  std::vector<double> t(names.size(), -1.0);
  std::ifstream in(summary["out_dir"].get<std::string>() + "/events.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["event"] != "bt" || e["to"] != to) continue;
    std::string node = e["node"];
    node = node.substr(node.rfind('/') + 1);        // the last element of the path
    node = node.substr(0, node.find("::"));          // without its uid
    for (size_t i = 0; i < names.size(); ++i) {
      if (t[i] < 0 && node == names[i]) t[i] = e["t_s"];
    }
  }
  return t;
}

std::vector<double> firstSuccess(const nlohmann::json& summary, const std::vector<std::string>& names) {
  return firstTransition(summary, names, "SUCCESS");
}

nlohmann::json run(const std::vector<std::string>& sets, bool* ok) {
  return test::runSummary("sag-bottle", sets, ok);
}

}  // namespace

// ---- Search on its own --------------------------------------------------------------------------------------

TEST(SagSearch, ABottleBehindTheRobotIsFoundAfterTheHalfTurn) {
  // The wrist circle leaves out the rear arc (Sec. III-A) and the end-effector scans at A and B look back
  // only to 135 deg here (the paper's trunk and legs occlude the rear; this camera's 56 deg field of view
  // would see it over our trunk from a full 180 deg scan): a bottle right behind needs the half turn.
  bool ok = false;
  const auto j = run(with({"behaviour.main_tree=Search", "scenario.duration_s=80", "sag.search.ee_scan_end_deg=135"},
                          placeBottle(2.5, 180)),
                     &ok);
  const auto& m = j["metrics"];
  EXPECT_EQ(j["behaviour"]["result"], "SUCCESS") << j.dump(2);
  EXPECT_EQ(m["search_turns"].get<int>(), 1);
  ASSERT_FALSE(m["time_to_detect_s"].is_null());
  // The 3-D estimate (median depth + the bottle's radius) lands on the bottle: depth noise at 2-3 m is
  // Z^2 0.08 / (390 * 0.05) = 2-4 cm RMS per pixel, the median over hundreds of pixels far less.
  EXPECT_LT(m["object_position_error_m"].get<double>(), 0.05);
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
}

TEST(SagSearch, BottlesOnEitherSideAreFoundWithoutTurning) {
  for (const double bearing : {95.0, -95.0}) {
    bool ok = false;
    const auto j = run(with({"behaviour.main_tree=Search", "scenario.duration_s=40"}, placeBottle(2.2, bearing)), &ok);
    const auto& m = j["metrics"];
    EXPECT_EQ(j["behaviour"]["result"], "SUCCESS") << "bearing " << bearing;
    EXPECT_EQ(m["search_turns"].get<int>(), 0) << "bearing " << bearing;
    EXPECT_LT(m["object_position_error_m"].get<double>(), 0.05) << "bearing " << bearing;
  }
}

// ---- Approach ---------------------------------------------------------------------------------------------------

TEST(SagApproach, StopsWithTheCameraAt0p7mFacingTheBottle) {
  bool ok = false;
  const auto j = run(with({"behaviour.main_tree=FindAndApproach", "scenario.duration_s=60"}, placeBottle(2.5, 120)), &ok);
  const auto& m = j["metrics"];
  ASSERT_EQ(j["behaviour"]["result"], "SUCCESS") << j.dump(2);
  EXPECT_NEAR(m["final_camera_depth_m"].get<double>(), 0.7, 0.1);
  // Facing it: the heading follows the end-effector, which looks at the bottle from the wrist 0.9 m ahead.
  EXPECT_LT(std::fabs(m["final_object_bearing_deg"].get<double>()), 10.0);
  EXPECT_FALSE(j["fell"].get<bool>());
}

// ---- Grasp --------------------------------------------------------------------------------------------------------

TEST(SagGrasp, AGraspOnNothingReopensBacksOffAndRetries) {
  // The grasp pose 0.35 m above the bottle's centre: the pads close on air, twice (sag.attempts=2).
  bool ok = true;
  const auto j = run(with({"sag.grasp.grasp_height_m=0.35", "sag.attempts=2", "scenario.duration_s=110"},
                          placeBottle(2.0, 0)),
                     &ok);
  const auto& m = j["metrics"];
  EXPECT_FALSE(ok);
  EXPECT_EQ(j["behaviour"]["result"], "FAILURE");
  EXPECT_EQ(m["grasp_attempts"].get<int>(), 2);
  EXPECT_EQ(countEvents(j, "grasp_missed"), 2);
  EXPECT_TRUE(m["time_to_grasp_s"].is_null());
  EXPECT_NEAR(m["final_object_height_m"].get<double>(), 0.60, 0.01);  // still on the stool, untouched
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
}

// ---- Reactive -----------------------------------------------------------------------------------------------------

TEST(SagReactive, ABottleMovedAwayMidApproachIsSearchedForAgainAndGrasped) {
  // A hand (a mocap body welded to the bottle) carries it from its stool at 120 deg to a second one at 60 deg
  // (2 m away, clear of the robot) while the robot walks towards it: the object is lost, looked for where it
  // was last seen, then found by the full search.
  bool ok = false;
  const auto j = run(with({"objects.stool2_position=[1.0,1.732]",
                           "objects.moves=[{start_s: 11.0, duration_s: 2.0, to: [1.0, 1.732, 0.60]}]"},
                          placeBottle(2.5, 120)),
                     &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  EXPECT_GE(m["object_losses"].get<int>(), 1);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
}

// Issue 24: a grip lost after the grasp is a missed grasp. A hand (the mocap carrier) takes the bottle out of the
// gripper and puts it on a second stool: during the lift, the robot lets go, looks for it again, finds it there and
// grasps it (the second of sag.attempts); during the hold with one attempt, the run ends in FAILURE, and the reason
// names the node whose failure ended it, not "every attempt used". The robot's own lift and hold come from the same
// run without the hand (deterministic up to the take); the hand takes the bottle 40% into each (the paper's robot:
// lift 34.7-40.2 s, taken at 36.9 s; hold 40.2-42.2 s, taken at 41.0 s).
TEST(SagReactive, AGripLostDuringTheLiftOrTheHoldIsHandledLikeAMissedGrasp) {
  const std::vector<std::string> stool2 = {"objects.stool2_position=[1.0,1.732]"};
  bool ok = false;
  const auto plain = run(stool2, &ok);
  ASSERT_TRUE(ok) << plain["behaviour"].dump();
  const std::vector<double> t = firstTransition(plain, {"LiftObject", "Hold"}, "RUNNING");
  const double hold_end = plain["sim_time_s"].get<double>();
  ASSERT_GT(t[0], 0);
  ASSERT_GT(t[1], t[0]);
  auto takenAt = [&](double at, double duration_s) {
    return with(stool2, {"scenario.duration_s=" + std::to_string(duration_s),
                         "objects.moves=[{start_s: " + std::to_string(at) + ", duration_s: 2.0, to: [1.0, 1.732, 0.60]}]"});
  };
  auto j = run(takenAt(t[0] + 0.4 * (t[1] - t[0]), 150.0), &ok);
  ASSERT_EQ(countEvents(j, "grip_lost"), 1) << "the hand no longer takes the bottle during the lift";
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  EXPECT_EQ(m["grasp_attempts"].get<int>(), 2);
  EXPECT_EQ(countEvents(j, "grasp_missed"), 0);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);

  j = run(with(takenAt(t[1] + 0.4 * (hold_end - t[1]), hold_end + 15.0), {"sag.attempts=1"}), &ok);
  ASSERT_EQ(countEvents(j, "grip_lost"), 1) << "the hand no longer takes the bottle during the hold";
  EXPECT_FALSE(ok);
  EXPECT_EQ(j["behaviour"]["result"], "FAILURE");
  const std::string why = j["behaviour"]["failure"].get<std::string>();
  EXPECT_NE(why.find("ObjectInGripper failed"), std::string::npos) << why;
  EXPECT_NE(why.find("in Hold"), std::string::npos) << why;
}

// Issue 24: a bottle close beside the robot. The wrist's crossing of the search circle brings the camera within
// 0.3 m of it, too close to see it whole: the Approach now backs off to the paper's 0.7 m camera depth (and the
// Grasp averages whole views only). Before, the grasp pose came from a border-cut view 2-4 cm off, the gripper
// (1 cm of clearance on each side of the bottle) came down on it, and every attempt missed.
TEST(SagClose, ABottleBesideTheRobotIsGraspedAtTheFirstAttempt) {
  for (const Placement p : {Placement{1.3, -90}, Placement{1.2, -70}}) {
    bool ok = false;
    const auto j = run(placeBottle(p.dist, p.bearing_deg), &ok);
    const auto& m = j["metrics"];
    EXPECT_TRUE(ok) << p.dist << " m at " << p.bearing_deg << " deg: " << j["behaviour"].dump();
    EXPECT_EQ(m["grasp_attempts"].get<int>(), 1) << p.dist << " m at " << p.bearing_deg << " deg";
    EXPECT_EQ(countEvents(j, "grasp_missed"), 0);
    EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
  }
}

// Issue 24: a bottle knocked over is seen lying on its side, and the run ends with that reason. Carried to a second
// stool behind and to the right of the robot, the bottle meets the searching arm on the way and falls to the floor;
// seen there whole, lying, ObjectUpright fails: FAILURE at once (before, the tree ran until the time was up).
TEST(SagKnockedOver, ABottleLyingOnTheFloorEndsTheRunWithTheReason) {
  bool ok = false;
  const auto j = run({"objects.stool2_position=[-1.414,-1.414]",
                      "objects.moves=[{start_s: 11.0, duration_s: 2.0, to: [-1.414, -1.414, 0.60]}]"},
                     &ok);
  const auto& m = j["metrics"];
  ASSERT_LT(m["final_object_height_m"].get<double>(), 0.1) << "the bottle no longer falls";
  EXPECT_FALSE(ok);
  EXPECT_EQ(j["behaviour"]["result"], "FAILURE");
  const std::string why = j["behaviour"]["failure"].get<std::string>();
  EXPECT_NE(why.find("ObjectUpright failed"), std::string::npos) << why;
  EXPECT_NE(why.find("lies on its side"), std::string::npos) << why;
  EXPECT_EQ(countEvents(j, "object_knocked_over"), 1);
  // At once: the run ends when the lying bottle is seen, long before the scenario's time is up (the paper's robot
  // sees it within 60 s; the Z1, its camera lower, at 79.8 s of the 120).
  std::ifstream events(j["out_dir"].get<std::string>() + "/events.jsonl");
  double seen_lying = -1;
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["event"] == "object_knocked_over") seen_lying = e["t_s"];
  }
  EXPECT_NEAR(j["sim_time_s"].get<double>(), seen_lying, 0.01);
  EXPECT_LT(j["sim_time_s"].get<double>(), test::testRobot().empty() ? 60.0 : 0.9 * 120.0);
}

// ---- A distractor ---------------------------------------------------------------------------------------------------

TEST(SagDistractor, ABlueCrateInTheSearchPathIsNotTakenForTheBottle) {
  // The arena's blue crate (0.25 m, the bottle's colour) on the floor 2 m away at 60 deg, between the initial
  // view and the bottle at 120 deg: the search sweeps over it first. In full view it is about four bottle
  // widths wide at any depth: rejected by its size (frames_wrong_size); seen in part over the robot's trunk
  // or beside the gripper's finger, as cut (frames_partial, the next test). Either way a target_rejected
  // event says so, the crate is never taken (no object loss) and the bottle is grasped.
  bool ok = false;
  const auto j = run(with({"objects.distractor_enabled=true", "objects.distractor_position=[1.0,1.732,0.125]"},
                          placeBottle(2.5, 120)),
                     &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  EXPECT_GE(m["held_for_s"].get<double>(), 2.0);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);  // the bottle (the crate is static)
  const auto& ts = m["target_selection"];
  EXPECT_GT(ts["frames_wrong_size"].get<long>() + ts["frames_partial"].get<long>(), 0) << ts.dump();
  EXPECT_GE(countEvents(j, "target_rejected"), 1);
  EXPECT_EQ(m["object_losses"].get<int>(), 0);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
}

TEST(SagDistractor, TheCrateSeenOverTheTrunkIsNotTakenForTheBottle) {
  // A reliability campaign's seed (issue 11, docs/reliability.md): heading 12 deg, depth noise 1.87x. Early in
  // the scan the crate's top shows over the robot's own trunk, a strip as low as a bottle is wide or a corner
  // of a bottle's size. Taken for the bottle, it was approached, lost when more of it came into view, found
  // again by the next scan, eight times until every attempt was used. Bordering the nearer trunk, it is now
  // cut (as at the image border: not taken at first sight), and the bottle is found and grasped.
  bool ok = false;
  const auto j = run({"scenario.seed=1", "robot.base_yaw_deg=11.9616739", "camera.depth_noise_scale=1.868007",
                      "objects.distractor_enabled=true", "objects.distractor_position=[1.0,1.732,0.125]"},
                     &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
  EXPECT_EQ(m["grasp_attempts"].get<int>(), 1);
  EXPECT_EQ(m["object_losses"].get<int>(), 0);  // before: 8, each a loss of the crate
  EXPECT_GT(m["target_selection"]["frames_partial"].get<long>(), 0);
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
}

// ---- End to end ---------------------------------------------------------------------------------------------------

class SagBottle : public ::testing::TestWithParam<Placement> {};

TEST_P(SagBottle, SearchesApproachesGraspsAndLiftsTheBottle) {
  const Placement p = GetParam();
  bool ok = false;
  const auto j = run(placeBottle(p.dist, p.bearing_deg), &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  // Success means: both pads on the bottle, >= 10 cm above where it stood, for the last 2 s, within 120 s.
  EXPECT_GE(m["held_for_s"].get<double>(), 2.0);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
  EXPECT_LE(j["sim_time_s"].get<double>(), 120.0);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  EXPECT_FALSE(m["time_to_detect_s"].is_null());
  EXPECT_FALSE(m["time_to_grasp_s"].is_null());
  // The phases' steps are the XML's nodes (config/trees/sag.xml), each done in turn.
  const std::vector<std::string> steps = {"WristToCrossing", "TurnToObject",  "WalkToObject",  "WalkIntoReach",
                                          "EstimateObject",  "PlaceBase",     "StopTrot",      "Settle",
                                          "LeanTrunk",       "ReachPreGrasp", "DescendToGrasp", "CloseGripper",
                                          "LiftObject"};
  const std::vector<double> t = firstSuccess(j, steps);
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_GE(t[i], 0.0) << steps[i] << " never succeeded";
    if (i > 0) {
      EXPECT_GE(t[i], t[i - 1]) << steps[i] << " before " << steps[i - 1];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Placements, SagBottle,
                         ::testing::Values(Placement{2.5, 120},    // the default: out of view, to the left
                                           Placement{2.5, 180},    // behind: needs the half turn
                                           Placement{3.3, -70},    // further than 3 m, to the right
                                           Placement{2.0, 30}),    // ahead, off-centre
                         [](const auto& info) {
                           const Placement& p = info.param;
                           return "d" + std::to_string(int(p.dist * 10)) + "_b" +
                                  (p.bearing_deg < 0 ? "m" : "") + std::to_string(int(std::fabs(p.bearing_deg)));
                         });
