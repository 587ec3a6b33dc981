// The base estimator (robot/estimation/base_estimator.h): its IMU prediction against closed-form motion, and the
// whole EKF (IMU + leg odometry of the estimated contacts) against the simulator's truth, in the shadow of the
// truth (estimation.source=truth) and driving the robot (estimation.source=ekf).
#include <gtest/gtest.h>

#include <cmath>

#include "robot/estimation/base_estimator.h"
#include "robot/estimation/start_alignment.h"
#include "support/pipeline.h"

using namespace sag;

namespace {
// The accelerometer's reading for a world acceleration a at attitude R: f = R^T (a - g).
ImuReading imuFor(const Eigen::Vector3d& a, const Eigen::Matrix3d& R, const Eigen::Vector3d& w_body) {
  ImuReading imu;
  imu.specific_force_mps2 = R.transpose() * (a - Eigen::Vector3d(0, 0, -9.81));
  imu.angular_rate_radps = w_body;
  return imu;
}
}  // namespace

// Without any update, the prediction is the IMU's integral: 1 m/s^2 forward for 1 s gives 1 m/s and 0.5 m; a yaw
// rate of 0.5 rad/s for 2 s turns the trunk by 1 rad (exact but for the rounding of 1000 steps).
TEST(BaseEstimator, ThePredictionIntegratesTheImuExactly) {
  estimation::BaseEstimator e;
  e.reset(Eigen::Vector3d(0, 0, 0.5), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  for (int k = 0; k < 1000; ++k) e.predict(imuFor(Eigen::Vector3d(1, 0, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), 1e-3);
  EXPECT_NEAR(e.estimate().linvel_world.x(), 1.0, 1e-9);
  EXPECT_NEAR(e.estimate().pos.x(), 0.5, 1e-9);
  EXPECT_NEAR(e.estimate().pos.z(), 0.5, 1e-9);  // gravity cancelled
  estimation::BaseEstimator r;
  r.reset(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Matrix3d R = r.estimate().quat.toRotationMatrix();
    r.predict(imuFor(Eigen::Vector3d::Zero(), R, Eigen::Vector3d(0, 0, 0.5)), 1e-3);
  }
  EXPECT_NEAR(headingOf(r.estimate().quat.toRotationMatrix()), 1.0, 1e-9);
  EXPECT_NEAR(r.estimate().linvel_world.norm(), 0.0, 1e-9);
}

// The start's pose from the feet against a pose built the other way: four feet's centres a radius above the floor
// at a trunk pose (roll 3 deg, pitch -5 deg, yaw given, height 0.52 m), seen from the trunk; the alignment gives
// that pose back. Uneven feet (one 2 cm higher) tilt the fitted floor (checked for the sign).
TEST(BaseEstimator, TheStartPoseFromTheFeetIsThePoseTheyWerePlacedAt) {
  const double r = 0.03;
  const estimation::StartPose start{Eigen::Vector2d(1.5, -0.4), 0.7};
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-5 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d p(1.5, -0.4, 0.52);
  const double xy[4][2] = {{0.45, 0.3}, {0.45, -0.3}, {-0.45, 0.3}, {-0.45, -0.3}};  // LF, RF, LH, RH on the floor
  std::array<Eigen::Vector3d, kNumLegs> feet;
  for (int l = 0; l < kNumLegs; ++l) {
    const Eigen::Vector3d world(p.x() + xy[l][0], p.y() + xy[l][1], r);
    feet[l] = q.conjugate() * (world - p);
  }
  const estimation::BasePose e = estimation::poseOnFeet(feet, r, start);
  EXPECT_LT((e.pos - p).norm(), 1e-12);
  EXPECT_LT(e.quat.angularDistance(q), 1e-12);
  // A level trunk, the left front foot on a 2 cm step: the fitted floor rises towards it, so relative to that floor
  // the trunk reads nose down (pitch > 0 in REP-103) and left side down (roll < 0).
  std::array<Eigen::Vector3d, kNumLegs> step;
  for (int l = 0; l < kNumLegs; ++l) step[l] = Eigen::Vector3d(xy[l][0], xy[l][1], r + (l == 0 ? 0.02 : 0.0) - 0.52);
  const Eigen::Matrix3d R = estimation::poseOnFeet(step, r, {}).quat.toRotationMatrix();
  EXPECT_GT(std::asin(-R(2, 0)), 0.0);
  EXPECT_LT(std::atan2(R(2, 1), R(2, 2)), 0.0);
}

// A lost IMU sample (NaN) coasts on the last rate at constant velocity; the estimate stays finite and the
// covariance grows.
TEST(BaseEstimator, ANaNImuSampleCoasts) {
  estimation::BaseEstimator e;
  e.reset(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0));
  ImuReading bad;
  bad.specific_force_mps2.setConstant(NAN);
  const double p0 = e.covariance().trace();
  for (int k = 0; k < 100; ++k) e.predict(bad, 1e-3);
  EXPECT_TRUE(e.estimate().pos.allFinite());
  EXPECT_NEAR(e.estimate().pos.x(), 0.03, 1e-9);
  EXPECT_GT(e.covariance().trace(), p0);
}

// Walking at 0.3 m/s for 20 s (5.6 m) with the EKF in the shadow of the truth, on the sensors' readings (the
// KVH 1775-like IMU, 17-bit encoders with the drive's 50 Hz velocity filter, torque sensors with noise and
// offsets): the figures for leg-IMU odometry (quadruped proprioceptive odometry reports 0.1-2% of the
// distance): position within 1.5% of the distance walked, velocity RMS within 0.05 m/s, attitude RMS within
// 0.5 deg. Measured: 0.30%, 0.005 m/s, 0.01 deg, a yaw drift of 0.0015 deg. And the robot walked as it always did
// (the reference drives it). The contact estimate is on at 25 foot-ticks where the simulator has no contact, the
// same count in walk, turn and trot-in-place: the drop onto the floor at t = 0 (spawned 8 mm above), which all
// runs share.
TEST(Estimator, WalkingTheShadowEkfKeepsItsPositionWithin1p5PercentOfTheDistance) {
  bool ok = false;
  const nlohmann::json j = test::runSummary("walk", {"camera.enabled=false", "estimation.source=truth"}, &ok);
  EXPECT_TRUE(ok);
  const nlohmann::json& e = j["estimation"];
  EXPECT_EQ(e["source"], "truth");
  EXPECT_GT(e["walked_m"].get<double>(), 5.0);
  EXPECT_LT(e["position_error_per_m_walked"].get<double>(), 0.015);
  EXPECT_LT(e["velocity_rms_mps"].get<double>(), 0.05);
  EXPECT_LT(e["attitude_rms_deg"].get<double>(), 0.5);
  EXPECT_LT(std::fabs(e["yaw_drift_deg"].get<double>()), 1.0);
  EXPECT_LE(e["contact_false_ticks"].get<long>(), 50);
  EXPECT_EQ(e["imu"], "tactical");
}

// Walking on the EKF (the robot runs on it, the default): the figures hold (measured 0.35%, 0.010 m/s, 0.013 deg),
// and the yaw drifts by nothing but the gyro's error (the legs' updates do not move it: 0.0015 deg in 20 s).
TEST(Estimator, WalkingOnItsOwnEstimateTheOdometryHoldsAndTheYawDoesNotDrift) {
  bool ok = false;
  const nlohmann::json j = test::runSummary("walk", {"camera.enabled=false", "estimation.source=ekf"}, &ok);
  EXPECT_TRUE(ok);
  const nlohmann::json& e = j["estimation"];
  EXPECT_EQ(e["source"], "ekf");
  EXPECT_GT(e["walked_m"].get<double>(), 5.0);
  EXPECT_LT(e["position_error_per_m_walked"].get<double>(), 0.015);
  EXPECT_LT(e["velocity_rms_mps"].get<double>(), 0.05);
  EXPECT_LT(e["attitude_rms_deg"].get<double>(), 0.5);
  EXPECT_LT(std::fabs(e["yaw_drift_deg"].get<double>()), 0.1);
  EXPECT_LT(j["metrics"]["base_height_max_error_m"].get<double>(), 0.03);
}

// Faults on the sensors reach the estimator. A gyro bias step of 0.005 rad/s (0.29 deg/s) on the roll axis at
// 5 s: the EKF, whose roll is observed through gravity and the legs' velocities, holds the attitude within
// 0.5 deg RMS (measured 0.34) and the odometry within 1.5% (0.72%). One foot on a slippery patch (friction 0.05
// from 3 s): the gate drops its slipping stance updates, more than twice the nominal walk's (measured 54 against
// 0: the touchdown's slide is not measured, estimation.ekf.velocity_delay_ticks), and the odometry holds within
// 1.5% (1.23%).
TEST(Estimator, AGyroBiasStepAndASlippingFootAreAbsorbedByTheEkf) {
  const std::vector<std::string> base = {"camera.enabled=false", "estimation.source=ekf"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), base.begin(), base.end());
    bool ok = false;
    nlohmann::json j = test::runSummary("walk", extra, &ok);
    EXPECT_TRUE(ok) << extra.back();
    EXPECT_LT(j["estimation"]["position_error_per_m_walked"].get<double>(), 0.015) << extra.back();
    return j;
  };
  const nlohmann::json step = with({"faults.imu.step_s=5", "faults.imu.gyro_step_radps=[0.005, 0, 0]"});
  EXPECT_EQ(step["faults"]["imu"]["step_s"], 5.0);
  EXPECT_LT(step["estimation"]["attitude_rms_deg"].get<double>(), 0.5);
  const nlohmann::json nominal = with({});
  const nlohmann::json slip = with({"faults.world.slip_leg=LF", "faults.world.slip_start_s=3",
                                    "faults.world.slip_friction=0.05"});
  EXPECT_EQ(slip["faults"]["world"]["slip"]["leg"], "LF");
  EXPECT_GT(slip["estimation"]["slip_rejections"].get<long>(), 2 * nominal["estimation"]["slip_rejections"].get<long>());
}

// The figure: trotting in place on its own estimate for 120 s, the estimate ends within 5 cm of the truth
// and its yaw within 1 deg (measured: 7.5 mm, 3e-4 deg; before the touchdown's slide was left out of the
// odometry, 2.5 mm/s of drift), and the robot keeps its height (the truth's) within 2 cm of the command.
TEST(Estimator, TrottingInPlace120sOnItsOwnEstimateItEndsWithin5cmAnd1Degree) {
  bool ok = false;
  const nlohmann::json j = test::runSummary("trot-in-place", {"camera.enabled=false", "scenario.duration_s=120"}, &ok);
  EXPECT_TRUE(ok) << j["checks"].dump();
  EXPECT_EQ(j["estimation"]["source"], "ekf");
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_LT(j["metrics"]["base_height_max_error_m"].get<double>(), 0.02);
  EXPECT_LT(j["estimation"]["position_error_end_m"].get<double>(), 0.05);
  EXPECT_LT(std::fabs(j["estimation"]["yaw_drift_deg"].get<double>()), 1.0);
  EXPECT_LT(j["estimation"]["attitude_rms_deg"].get<double>(), 0.5);
}

// The IMU as a fault's channel (faults.state.*_channel=imu): 50 ms of NaN (a lost link) or of a held reading (a
// frozen driver) while walking on the EKF. The EKF coasts through the NaN on the last rate at constant velocity and
// takes the held reading for what it is; the robot walks on, nothing trips, and the estimate stays within a few
// centimetres (measured after 8 s: 1.6 cm with either, 1.5 cm without the fault).
TEST(Estimator, ALostOrFrozenImuIsRiddenThroughOnTheEkf) {
  for (const char* kind : {"dropout", "stuck"}) {
    bool ok = false;
    const std::string k = std::string("faults.state.") + kind;
    const nlohmann::json j = test::runSummary(
        "walk", {"camera.enabled=false", "estimation.source=ekf", "scenario.duration_s=8", k + "_channel=imu",
                 k + "_start_s=4", k + "_ticks=50"},
        &ok);
    EXPECT_TRUE(ok) << kind;
    EXPECT_EQ(j["metrics"]["supervisor"], "none") << kind;
    EXPECT_LT(j["estimation"]["position_error_end_m"].get<double>(), 0.05) << kind;
    EXPECT_LT(j["estimation"]["attitude_rms_deg"].get<double>(), 0.5) << kind;
  }
}

// The pushes on the robot's own estimate: trotting in place, 300 N from the front and from the back and
// 400 N from the side for 0.2 s (60 and 80 N s: a 0.4-0.6 m/s kick of the 140 kg robot); it recovers each, and
// the estimate stays within centimetres of the truth through it.
TEST(Estimator, OnItsOwnEstimateTheTrottingRobotRecoversFrom300NFrontAndBackAnd400NSidePushes) {
  for (const char* force : {"[300.0, 0.0, 0.0]", "[-300.0, 0.0, 0.0]", "[0.0, 400.0, 0.0]"}) {
    bool ok = false;
    const nlohmann::json j = test::runSummary(
        "push", {"camera.enabled=false",
                 std::string("pushes=[{body: trunk, force: ") + force + ", start_s: 4.0, duration_s: 0.2}]"},
        &ok);
    EXPECT_TRUE(ok) << force << " " << j["checks"].dump();
    EXPECT_EQ(j["estimation"]["source"], "ekf");
    EXPECT_FALSE(j["fell"].get<bool>()) << force;
    EXPECT_LT(j["estimation"]["position_error_max_m"].get<double>(), 0.05) << force;
    EXPECT_LT(j["estimation"]["attitude_rms_deg"].get<double>(), 0.5) << force;
  }
}
