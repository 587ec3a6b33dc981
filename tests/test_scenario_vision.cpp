// Scenario tests of the vision issue: rendered camera, colour segmentation, IBVS on the wrist (eq. 8-10),
// the whole robot simulated (trunk controller, compliant Shelbow).
#include <gtest/gtest.h>

#include <cstdlib>

#include "support/pipeline.h"

using namespace sag;

namespace {
nlohmann::json run(const std::string& name, const std::vector<std::string>& sets = {}) {
  const auto j = test::runSummary(name, sets);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<int>(), 0);
  return j;
}
}  // namespace

TEST(ScenarioVision, StandingTheFeatureErrorDecaysAtLambdaAndCentresWithin1p5s) {
  const auto j = run("visual-servo");
  EXPECT_EQ(test::monitorViolations(j), "");
  const auto& m = j["metrics"];
  EXPECT_GT(m["feature_err_initial"].get<double>(), 0.3);  // it did start off-centre
  // |e| ~ exp(-lambda t): the fitted rate within 25% of lambda = 3 (camera rate and latency included).
  EXPECT_NEAR(m["decay_rate_fit"].get<double>(), 3.0, 0.25 * 3.0);
  ASSERT_FALSE(m["time_to_center_s"].is_null());
  EXPECT_LE(m["time_to_center_s"].get<double>(), 1.5);
  EXPECT_LT(m["feature_err_final"].get<double>(), 0.01);
  EXPECT_TRUE(j["success"].get<bool>()) << j.dump(2);
}

TEST(ScenarioVision, TheJointSpaceLawAlsoCentres) {
  const auto j = run("visual-servo", {"vision.law=joint_space"});
  ASSERT_FALSE(j["metrics"]["time_to_center_s"].is_null());
  EXPECT_LE(j["metrics"]["time_to_center_s"].get<double>(), 1.5);
  EXPECT_LT(j["metrics"]["feature_err_final"].get<double>(), 0.01);
}

// The ablation's seven-joint servos (issue 10): the IBVS twist through all seven arm joints, in joint
// impedance (full_arm_ibvs) or in the stiff velocity-controlled arm, centres the static bottle as the
// wrist-only law does (within the same 1.5 s, to below 0.01), on the robot's EKF. The stiff arm also with the
// bottle 2 and 5 cm further aside: with its damping on the drives' 50 Hz-filtered velocity its wrist rang there
// (J5 beyond its velocity limit, then the following hold; 5 of 10 placements at 1 cm steps failed, on the EKF or
// the reference alike); its loops now damp on the encoders' difference, as a drive's own loop does.
TEST(ScenarioVision, FullArmServosCentreLikeTheWristOnlyLaw) {
  struct Case {
    const char* mode;
    double y;
  };
  for (const Case c : {Case{"full_arm_ibvs", -0.30}, Case{"velocity", -0.30}, Case{"velocity", -0.32},
                       Case{"velocity", -0.35}}) {
    const std::string xy = "2.0," + std::to_string(c.y);
    const auto j = run("visual-servo", {std::string("arm.mode=") + c.mode, "objects.stool_position=[" + xy + "]",
                                        "objects.bottle_position=[" + xy + ",0.60]"});
    ASSERT_FALSE(j["metrics"]["time_to_center_s"].is_null()) << c.mode << " " << c.y;
    EXPECT_LE(j["metrics"]["time_to_center_s"].get<double>(), 1.5) << c.mode << " " << c.y;
    EXPECT_LT(j["metrics"]["feature_err_final"].get<double>(), 0.01) << c.mode << " " << c.y;
    EXPECT_TRUE(j["success"].get<bool>()) << c.mode << " " << c.y;
  }
}

// Issue 24: the bottle half in view at the start, cut by the image's right border (the stool 0.2 m right of the
// default) or by its top one (3 m ahead), is taken at first sight and centred as fast as one in full view
// (within 1.5 s, to below 0.01); before, every frame was "cut" and the run ended with in_view_fraction 0.
// On the robot's EKF and on the base's reference alike. (Until the EKF's start tracked a trunk still settling on
// its legs, the EKF's robot was still moving at the servo's start, and centred only at 3.0 s at 2 m.)
TEST(ScenarioVision, ABottleHalfInViewAtTheStartIsTakenAndCentred) {
  for (const char* source : {"truth", "ekf"}) {
    for (const char* xy : {"2.0,-0.5", "3.0,-0.3"}) {
      const auto j = run("visual-servo", {std::string("objects.stool_position=[") + xy + "]",
                                          std::string("objects.bottle_position=[") + xy + ",0.60]",
                                          std::string("estimation.source=") + source});
      const auto& m = j["metrics"];
      EXPECT_EQ(m["target_selection"]["frames_partial"].get<long>(), 0) << xy << " " << source;
      EXPECT_DOUBLE_EQ(m["in_view_fraction"].get<double>(), 1.0) << xy << " " << source;
      ASSERT_FALSE(m["time_to_center_s"].is_null()) << xy << " " << source;
      EXPECT_LE(m["time_to_center_s"].get<double>(), 1.5) << xy << " " << source;
      EXPECT_LT(m["feature_err_final"].get<double>(), 0.01) << xy << " " << source;
      EXPECT_TRUE(j["success"].get<bool>()) << xy << " " << source;
    }
  }
}

TEST(ScenarioVision, TrottingTheBottleStaysInViewWithErrorBelow0p15) {
  const auto j = run("visual-servo-trot");
  EXPECT_EQ(test::monitorViolations(j), "");
  EXPECT_DOUBLE_EQ(j["metrics"]["in_view_fraction"].get<double>(), 1.0);
  EXPECT_LT(j["metrics"]["feature_err_max"].get<double>(), 0.15);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_TRUE(j["success"].get<bool>()) << j.dump(2);
}

TEST(ScenarioVision, LostFramesAndDepthNoiseDegradeGracefully) {
  // A third of the frames dropped and 4x the D435i noise floor: still centred, more slowly.
  const auto j = run("visual-servo", {"camera.drop_probability=0.33", "camera.depth_noise_scale=4",
                                      "scenario.duration_s=5"});
  EXPECT_LT(j["metrics"]["feature_err_final"].get<double>(), 0.02);
  EXPECT_GT(j["camera_frames"]["dropped"].get<int>(), 20);
}

// Half the frames dropped (issue 11): every captured frame is accounted for (delivered, dropped, overwritten or
// still in flight at the end), every delivered one was processed, and the robot, which only sees the gaps in the
// stream, counts as many missing frames as the camera dropped (up to those before the first delivered frame and
// those after the last one that are not yet overdue). Runs of four or more drops (p = 1/16 at each frame) outlast
// the 3-frame hold: the wrist rate decays, and says so.
TEST(ScenarioVision, HalfTheFramesDroppedAreAllAccountedFor) {
  const auto j = run("visual-servo", {"camera.drop_probability=0.5", "scenario.duration_s=4"});
  const auto& cf = j["camera_frames"];
  const long captured = cf["captured"].get<long>(), delivered = cf["delivered"].get<long>();
  const long dropped = cf["dropped"].get<long>(), overwritten = cf["overwritten"].get<long>();
  EXPECT_EQ(captured, delivered + dropped + overwritten + cf["in_flight"].get<long>()) << cf.dump();
  EXPECT_EQ(cf["processed"].get<long>(), delivered);
  EXPECT_EQ(overwritten, 0);  // a constant latency never fills the ring
  EXPECT_GT(dropped, 0.35 * captured);
  EXPECT_LT(dropped, 0.65 * captured);
  EXPECT_LE(std::labs(cf["missing"].get<long>() - dropped), 3) << cf.dump();
  EXPECT_EQ(test::countEvents(j, "camera_frame_late"), cf["late_gaps"].get<long>());
  EXPECT_GT(cf["servo_decays"].get<long>(), 0);
  EXPECT_EQ(test::countEvents(j, "visual_servo_decay"), cf["servo_decays"].get<long>());
  // in_view_fraction over the delivered frames (the bottle stays in view: all of them).
  EXPECT_DOUBLE_EQ(j["metrics"]["in_view_fraction"].get<double>(), 1.0);
}
