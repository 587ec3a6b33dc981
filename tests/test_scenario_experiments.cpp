// The paper's Sec. V experiments with people in the room, through the real pipeline (physics, people moved
// by mocap acting through springs and welds, rendered camera, colour segmentation, IBVS, the SAG tree):
//   disturbance (V-A): a person moves the forearm 10 cm along +y, -y, +z, -z of the base while the robot trots
//                      in place and the wrist servoes, at the paper's gains;
//   throw (V-C):       a bottle thrown between two people, tracked, then taken from the catcher's hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "support/pipeline.h"

using namespace sag;
using test::countEvents;

// The best law (the paper's IBVS plus the ego-motion compensation, the scenario's default) keeps the bottle in
// every delivered frame through all four pushes, and the image is centred again (|(x, y)| < 0.02) within
// 1.5 s of each let-go. The spring really pulled: the forearm moved most of the hand's 10 cm, and the force
// is the spring's k x, bounded by k times the hand's travel (2000 N/m x 0.1 m).
TEST(Disturbance, BestLawKeepsTheBottleInViewAndRecentres) {
  bool ok = false;
  const auto j = test::runSummary("disturbance", {}, &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j.dump(2);
  EXPECT_EQ(test::monitorViolations(j), "");
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(m["in_view_fraction"].get<double>(), 1.0);
  ASSERT_EQ(m["pushes"].size(), 4u);
  for (const auto& rt : m["recenter_time_s"]) {
    ASSERT_FALSE(rt.is_null()) << m["pushes"].dump(2);
    EXPECT_LT(rt.get<double>(), 1.5);
  }
  EXPECT_GT(m["max_forearm_displacement_m"].get<double>(), 0.08);
  EXPECT_LT(m["max_forearm_displacement_m"].get<double>(), 0.12);
  EXPECT_GT(m["max_interaction_force_n"].get<double>(), 2.0);
  EXPECT_LT(m["max_interaction_force_n"].get<double>(), 2000.0 * 0.1);
  EXPECT_LT(m["max_base_tilt_deg"].get<double>(), 5.0);
  EXPECT_EQ(countEvents(j, "push_attach"), 4);
  EXPECT_EQ(countEvents(j, "push_release"), 4);
}

// Issue 24: a 15 cm forearm push. Pushed up, the wrist point rises 0.24 m and J6 comes within 0.11-0.17 rad of
// its singularity (J5 and J7 aligned): the camera's pitch then takes J5 and J7 counter-rotating at 1 / sin(J6) =
// 6-9 times its own rate, and at the IBVS's former wrist bound of 2 rad/s the bottle left the image (75% of the
// frames in view, never recentred after the z pushes). At 4 rad/s (the Gen3's 4.36 less 8%) the +z push is
// followed and every let-go recentres within 1.5 s; the Shelbow's swing after the let-go still takes the bottle
// out for 1.8 s at the paper's 5 N s/m (no joint friction in the model), not at the vision scenarios' 15.
TEST(Disturbance, AFifteenCentimetrePushIsFollowedAtTheWristsSpeed) {
  const std::vector<std::string> push15 = {"person_push.distance_m=0.15"};
  auto j = test::runSummary("disturbance", push15);
  auto m = j["metrics"];
  EXPECT_GT(m["max_forearm_displacement_m"].get<double>(), 0.13);
  EXPECT_GT(m["in_view_fraction"].get<double>(), 0.88);
  ASSERT_EQ(m["recenter_time_s"].size(), 4u);
  for (const auto& rt : m["recenter_time_s"]) {
    ASSERT_FALSE(rt.is_null()) << m["pushes"].dump(2);
    EXPECT_LT(rt.get<double>(), 1.5);
  }
  EXPECT_EQ(test::monitorViolations(j), "");

  bool ok = false;
  j = test::runSummary("disturbance", {"person_push.distance_m=0.15", "arm.shelbow_kd=[20,15,15]"}, &ok);
  EXPECT_TRUE(ok) << j["checks"].dump();
  EXPECT_DOUBLE_EQ(j["metrics"]["in_view_fraction"].get<double>(), 1.0);

  // The Gen3's J6 near its singularity needs the wrist's speed; the Z1 (no such posture under this push) keeps
  // the bottle in view at 2 rad/s too (measured: 100%).
  if (!test::testRobot().empty()) return;
  j = test::runSummary("disturbance", {"person_push.distance_m=0.15", "vision.max_qd=2.0"});
  m = j["metrics"];
  EXPECT_LT(m["in_view_fraction"].get<double>(), 0.8);  // the former bound: the +z push loses it
}

// The paper's law alone on the same pushes and seed: the compliant Shelbow's swing (the lever of a forearm
// push moves the wrist point) takes the bottle out of the image for a part of the frames; the compensation
// is what keeps it in (docs/results.md).
TEST(Disturbance, PaperLawAloneLosesFramesTheCompensationKeeps) {
  if (!test::testRobot().empty()) {
    GTEST_SKIP() << "the Gen3's finding: on the Z1 the paper's law alone keeps the bottle in every frame (measured)";
  }
  const auto j = test::runSummary("disturbance", {"vision.compensate_ego_motion=false"});
  const auto& m = j["metrics"];
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_LT(m["in_view_fraction"].get<double>(), 1.0);
  EXPECT_GT(m["in_view_fraction"].get<double>(), 0.5);  // it is pushed away, not lost for good
}

// The throw, shortened to the flight and the seconds after: with the target feed-forward the bottle is in
// view in >= 95% of the frames delivered during the flight (the target); the paper's law alone lags
// the 1.7 rad/s bearing rate by about omega / lambda = 0.58 rad, more than the 0.48 rad half field of view,
// and loses it on the same seed.
TEST(Throw, FeedForwardKeepsTheFlightInViewThePaperLawLosesIt) {
  const std::vector<std::string> shorter = {"scenario.duration_s=6"};
  auto ff_sets = shorter;
  ff_sets.push_back("vision.target_feedforward=true");
  // (both runs write the test's one run folder: each one's events are counted before the next run)
  const auto paper = test::runSummary("throw", shorter);
  const int paper_lost = countEvents(paper, "object_lost");
  const auto ff = test::runSummary("throw", ff_sets);
  const int ff_lost = countEvents(ff, "object_lost");
  for (const auto* j : {&ff, &paper}) {
    const auto& m = (*j)["metrics"];
    EXPECT_EQ((*j)["mujoco_warnings"].get<int>(), 0);
    ASSERT_EQ(m["flights"].get<int>(), 1) << m.dump(2);
    EXPECT_EQ(m["people"]["catches"].get<int>(), 1);
    // 0.60 s of flight at 30 Hz: 18 frames.
    EXPECT_NEAR(m["flight_time_s"].get<double>(), 0.60, 0.03);
    EXPECT_NEAR(m["flight_frames"].get<double>(), 18, 1);
    EXPECT_LT(m["time_to_detect_s"].get<double>(), 3.0);  // found in the hand before the throw
  }
  const double in_ff = ff["metrics"]["in_view_fraction_flight"].get<double>();
  const double in_paper = paper["metrics"]["in_view_fraction_flight"].get<double>();
  EXPECT_GE(in_ff, 0.95);
  EXPECT_LT(in_paper, in_ff);
  // and the image error over the flight's frames peaks lower with it (the paper's law's last detected frames
  // are at the image edge before it loses the bottle)
  EXPECT_LT(ff["metrics"]["feature_err_max_flight"].get<double>(),
            paper["metrics"]["feature_err_max_flight"].get<double>());
  EXPECT_EQ(ff_lost, 0);
  EXPECT_GE(paper_lost, 1);
}

// A failed catch breaks nothing: the bottle falls, the people's record says so, the run goes on with no
// MuJoCo warning or fall, and the tree goes back to searching.
TEST(Throw, DroppedBottleIsReportedAndSearchedFor) {
  const auto j = test::runSummary("throw", {"throws.caught=false", "scenario.duration_s=15"});
  const auto& m = j["metrics"];
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_EQ(m["people"]["drops"].get<int>(), 1) << m["people"].dump(2);
  EXPECT_EQ(m["people"]["catches"].get<int>(), 0);
  EXPECT_LT(m["final_object_height_m"].get<double>(), 0.15);  // on the floor
  EXPECT_NE(j["people_outcome"].get<std::string>().find("dropped"), std::string::npos) << j["people_outcome"];
  EXPECT_GE(countEvents(j, "drop"), 1);
}

// The whole throw experiment with the feed-forward: found in person1's hand, tracked through the flight,
// approached in person2's hand, taken from it (person2 lets go when both pads touch) and lifted.
TEST(Throw, EndToEndTheRobotTakesTheCaughtBottleFromTheHand) {
  bool ok = false;
  const auto j = test::runSummary("throw", {"vision.target_feedforward=true"}, &ok);
  const auto& m = j["metrics"];
  EXPECT_TRUE(ok) << j["people_outcome"] << "\n" << m.dump(2);
  EXPECT_TRUE(j["checks"]["grasped"].get<bool>());
  EXPECT_EQ(test::monitorViolations(j), "");
  EXPECT_GE(m["in_view_fraction_flight"].get<double>(), 0.95);
  EXPECT_EQ(m["people"]["catches"].get<int>(), 1);
  EXPECT_EQ(m["people"]["handovers"].get<int>(), 1);
  EXPECT_GE(m["object_lift_m"].get<double>(), 0.10);
  EXPECT_FALSE(m["time_to_grasp_s"].is_null());
}

// The ablation's three arms (issue 10), each on the first push of `disturbance` (8 s: the push at 4 s, let go
// at 6 s): each keeps the bottle in view and recentres within 1.5 s. The stiff velocity-controlled arm
// (2000 N m/rad joint loops) barely yields to the spring, so it transmits several times the force of the
// paper's compliant Shelbow (50 N/m at the wrist point); with the rigid arm's limit k x = 2000 N/m x 0.1 m.
TEST(Ablation, EachArmModePassesAShortDisturbanceRun) {
  double force[3] = {0, 0, 0};
  const char* modes[3] = {"impedance", "full_arm_ibvs", "velocity"};
  for (int i = 0; i < 3; ++i) {
    bool ok = false;
    const auto j = test::runSummary("disturbance", {std::string("arm.mode=") + modes[i], "scenario.duration_s=8"}, &ok);
    const auto& m = j["metrics"];
    EXPECT_TRUE(ok) << modes[i] << ": " << j.dump(2);
    EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0) << modes[i];
    EXPECT_DOUBLE_EQ(m["in_view_fraction"].get<double>(), 1.0) << modes[i];
    ASSERT_EQ(m["recenter_time_s"].size(), 1u) << modes[i];
    ASSERT_FALSE(m["recenter_time_s"][0].is_null()) << modes[i];
    EXPECT_LT(m["recenter_time_s"][0].get<double>(), 1.5) << modes[i];
    force[i] = m["max_interaction_force_n"].get<double>();
    EXPECT_LT(force[i], 2000.0 * 0.1) << modes[i];
  }
  std::printf("peak push force: impedance %.1f N, full_arm_ibvs %.1f N, velocity %.1f N\n", force[0], force[1],
              force[2]);
  EXPECT_LT(2.0 * force[0], force[2]);
}
