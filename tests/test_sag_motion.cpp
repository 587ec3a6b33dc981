// Motion generation of Search, Approach and Grasp (paper, Sec. III): the geometry, exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "robot/behavior/sag_motion.h"

using namespace sag::behavior;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kTol = 1e-12;

// Central difference of a function of one variable.
template <class F>
Vector3d derivative(F f, double x, double h = 1e-6) {
  return (f(x + h) - f(x - h)) / (2 * h);
}

double horizontalDistance(const Vector3d& a, const Vector3d& b) { return (a - b).head<2>().norm(); }

}  // namespace

// ---- Search ----------------------------------------------------------------------------------------------------

TEST(SearchMotion, TheWristCircleIsAtItsRadiusAndHeightAboutTheArmBase) {
  const SearchParams p;
  for (double phi = -M_PI; phi <= M_PI; phi += 0.1) {
    const Vector3d w = searchWristPoint(p, phi);
    EXPECT_NEAR(horizontalDistance(w, p.arm_base_hf), p.wrist_radius_m, kTol);
    EXPECT_NEAR(w.z(), p.wrist_height_m, kTol);
  }
  // phi = 0 is straight ahead of the arm base, phi = pi/2 to its left.
  EXPECT_NEAR(searchWristPoint(p, 0).x(), p.arm_base_hf.x() + p.wrist_radius_m, kTol);
  EXPECT_NEAR(searchWristPoint(p, M_PI / 2).y(), p.arm_base_hf.y() + p.wrist_radius_m, kTol);
}

TEST(SearchMotion, TheWristVelocityIsTheDerivativeAlongTheCircle) {
  const SearchParams p;
  const double phi_dot = p.wrist_rate_rad_s;
  for (double phi : {-1.5, 0.0, 0.7, 2.0}) {
    const Vector3d v = searchWristVelocity(p, phi, phi_dot);
    const Vector3d fd = derivative([&](double a) { return searchWristPoint(p, a); }, phi) * phi_dot;
    EXPECT_LT((v - fd).norm(), 1e-8);
    EXPECT_NEAR(v.norm(), p.wrist_radius_m * phi_dot, kTol);  // 0.4 m at 0.4 rad/s: 0.16 m/s
    EXPECT_NEAR(v.dot(searchWristPoint(p, phi) - p.arm_base_hf), 0.0, kTol);  // tangent to the circle
  }
}

TEST(SearchMotion, LimitPointsAAndBAreMirrorImagesLeftAndRight) {
  const SearchParams p;  // limit_a == limit_b
  const Vector3d A = searchLimitA(p), B = searchLimitB(p);
  EXPECT_GT(A.y(), 0.0);
  EXPECT_LT(B.y(), 0.0);
  EXPECT_NEAR(A.x(), B.x(), kTol);
  EXPECT_NEAR(A.y() - p.arm_base_hf.y(), -(B.y() - p.arm_base_hf.y()), kTol);
  EXPECT_NEAR(A.z(), B.z(), kTol);
  // 120 deg from forward: behind the arm base, beside the trunk.
  EXPECT_NEAR(A.x(), p.arm_base_hf.x() + p.wrist_radius_m * std::cos(p.limit_a_rad), kTol);
  EXPECT_LT(A.x(), p.arm_base_hf.x());
  EXPECT_TRUE(onSearchArc(p, 0.0));
  EXPECT_TRUE(onSearchArc(p, p.limit_a_rad));
  EXPECT_FALSE(onSearchArc(p, M_PI));  // straight back is the excluded arc
}

TEST(SearchMotion, TheDefaultCircleStaysInsideTheWristReach) {
  SearchParams p;
  // Shoulder above the arm base: the distance is hypot(R, h - z_shoulder) all around.
  EXPECT_NEAR(searchReachMargin(p), std::hypot(0.40, 0.40 - 0.2228) - kGen3ShoulderToWristM, kTol);
  EXPECT_TRUE(searchCircleReachable(p));
  EXPECT_NEAR(kGen3ShoulderToWristM, 0.7351, 1e-12);
  p.wrist_radius_m = 0.75;  // beyond the 0.735 m reach: singular
  EXPECT_FALSE(searchCircleReachable(p));
}

TEST(SearchMotion, TheBackwardScanKeepsTheWristToEndEffectorDistanceAndTheToolPitch) {
  const SearchParams p;
  for (SearchSide side : {SearchSide::Left, SearchSide::Right}) {
    const Vector3d limit = side == SearchSide::Left ? searchLimitA(p) : searchLimitB(p);
    for (double s = 0; s <= 1.0; s += 0.05) {
      const ArmPoseRef r = backwardScan(p, side, s);
      EXPECT_LT((r.pose.wrist_hf - limit).norm(), kTol);  // the circle is centred at the limit point
      EXPECT_NEAR((r.pose.ee_hf - r.pose.wrist_hf).norm(), p.ee_radius_m, kTol);
      const Eigen::Matrix3d& R = r.pose.ee_rot_hf;
      EXPECT_NEAR(R.col(2).z(), -std::sin(p.ee_pitch_rad), kTol);  // pitch fixed
      EXPECT_NEAR(R.col(0).z(), 0.0, kTol);                          // roll fixed: fingers horizontal
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), kTol);
      EXPECT_NEAR(R.determinant(), 1.0, kTol);
      EXPECT_LT(((r.pose.ee_hf - r.pose.wrist_hf) - p.ee_radius_m * R.col(2)).norm(), kTol);
      EXPECT_NEAR(r.wrist_vel_hf.norm(), 0.0, kTol);
    }
    // From outward (the limit's direction) to backward (-x).
    const double sign = side == SearchSide::Left ? 1 : -1;
    const Vector3d d0 = backwardScan(p, side, 0).pose.ee_rot_hf.col(2);
    const Vector3d d1 = backwardScan(p, side, 1).pose.ee_rot_hf.col(2);
    EXPECT_NEAR(std::atan2(d0.y(), d0.x()), sign * p.limit_a_rad, 1e-12);
    EXPECT_NEAR(std::fabs(std::atan2(d1.y(), d1.x())), M_PI, 1e-9);
    // The velocity is the derivative at the nominal yaw rate: phase advances at rate / range.
    const double phase_rate = 1.0 / backwardScanDuration(p, side);
    const Vector3d fd = derivative([&](double s) { return backwardScan(p, side, s).pose.ee_hf; }, 0.5) * phase_rate;
    EXPECT_LT((backwardScan(p, side, 0.5).ee_vel_hf - fd).norm(), 1e-8);
    EXPECT_NEAR(backwardScan(p, side, 0.5).ee_vel_hf.norm(),
                p.ee_radius_m * std::cos(p.ee_pitch_rad) * p.ee_scan_rate_rad_s, 1e-12);
  }
  // (pi - 2.1) rad at 0.5 rad/s.
  EXPECT_NEAR(backwardScanDuration(p, SearchSide::Left), (M_PI - 2.1) / 0.5, 1e-6);
}

TEST(SearchMotion, OnTheCircleTheToolPointsOutwardAtTheScanPitch) {
  const SearchParams p;
  const ArmPoseRef r = searchCirclePose(p, 0.8, p.wrist_rate_rad_s);
  const Vector3d out = (r.pose.wrist_hf - p.arm_base_hf).normalized();
  const Vector3d tool = r.pose.ee_rot_hf.col(2);
  EXPECT_NEAR(std::atan2(tool.y(), tool.x()), std::atan2(out.y(), out.x()), kTol);
  EXPECT_NEAR((r.pose.ee_hf - r.pose.wrist_hf).norm(), p.ee_radius_m, kTol);
  const Vector3d fd =
      derivative([&](double a) { return searchCirclePose(p, a, 0).pose.ee_hf; }, 0.8) * p.wrist_rate_rad_s;
  EXPECT_LT((r.ee_vel_hf - fd).norm(), 1e-8);
}

TEST(SearchMotion, ToolRotationZeroIsTheGen3HomeToolFrame) {
  // At "home" the tool axis points forward and the fingers close along the HF y axis (RobotModel at home:
  // R_ee = [0 0 1; 1 0 0; 0 1 0] to 1e-5).
  Eigen::Matrix3d home;
  home << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_LT((toolRotation(0, 0) - home).norm(), kTol);
  // Straight down, yaw 0: fingers still along y, tool along -z.
  EXPECT_LT((toolRotation(0, M_PI / 2).col(2) - Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((toolRotation(0, M_PI / 2).col(0) - Vector3d(0, 1, 0)).norm(), 1e-12);
}

TEST(SearchMotion, ABlendKeepsTheToolLengthAndItsVelocityIsTheDerivative) {
  const ArmPose a{Vector3d(0.83, 0, 0.37), Vector3d(0.83 + 0.2875, 0, 0.37), toolRotation(0, 0)};
  ArmPose b;
  b.ee_rot_hf = toolRotation(0.2, M_PI / 2);
  b.ee_hf = Vector3d(0.9, 0.1, 0.27);
  b.wrist_hf = b.ee_hf - 0.2875 * b.ee_rot_hf.col(2);
  const double T = 2.0;
  EXPECT_LT((blendPoses(a, b, 0, T).pose.ee_hf - a.ee_hf).norm(), kTol);
  EXPECT_LT((blendPoses(a, b, T, T).pose.ee_hf - b.ee_hf).norm(), 1e-12);
  EXPECT_LT((blendPoses(a, b, T, T).pose.ee_rot_hf - b.ee_rot_hf).norm(), 1e-12);
  EXPECT_LT((blendPoses(a, b, T + 1, T).pose.wrist_hf - b.wrist_hf).norm(), 1e-12);  // holds after T
  for (double t = 0; t <= T; t += 0.1) {
    const ArmPoseRef r = blendPoses(a, b, t, T);
    EXPECT_NEAR((r.pose.ee_hf - r.pose.wrist_hf).norm(), 0.2875, 1e-12);
    const Vector3d fd = derivative([&](double x) { return blendPoses(a, b, x, T).pose.ee_hf; }, t);
    if (t > 1e-9 && t < T - 1e-9) {
      EXPECT_LT((r.ee_vel_hf - fd).norm(), 1e-7) << t;
    }
  }
  EXPECT_NEAR(blendPoses(a, b, 0, T).ee_vel_hf.norm(), 0.0, kTol);  // minimum jerk: starts and ends at rest
  EXPECT_NEAR(blendPoses(a, b, T, T).wrist_vel_hf.norm(), 0.0, kTol);
}

// ---- Approach --------------------------------------------------------------------------------------------------

TEST(ApproachMotion, TheWristGoesWhereTheLineToTheObjectCrossesTheCircle) {
  const SearchParams p;
  for (const Vector3d& obj : {Vector3d(2.0, 0.5, 0.1), Vector3d(1.5, -0.9, 0.0), Vector3d(3.0, 0.0, 0.3)}) {
    const WristTarget t = approachWristTarget(p, obj, sideOf(obj));
    EXPECT_FALSE(t.clamped);
    EXPECT_NEAR(horizontalDistance(t.pos_hf, p.arm_base_hf), p.wrist_radius_m, 1e-12);  // on the circle
    EXPECT_NEAR(t.pos_hf.x() * obj.y() - t.pos_hf.y() * obj.x(), 0.0, 1e-12);        // on the base-object line
    EXPECT_GT(t.pos_hf.head<2>().dot(obj.head<2>()), 0.0);                               // on the object's side
    EXPECT_LT(t.pos_hf.head<2>().norm(), obj.head<2>().norm());                          // between them
    EXPECT_NEAR(t.pos_hf.z(), p.wrist_height_m, kTol);
    EXPECT_LT((searchWristPoint(p, t.phi) - t.pos_hf).norm(), kTol);
  }
  // Straight ahead: phi = 0, the front of the circle.
  EXPECT_NEAR(approachWristTarget(p, Vector3d(2, 0, 0), SearchSide::Left).phi, 0.0, kTol);
}

TEST(ApproachMotion, OnTheRearArcTheWristIsClampedToAOrB) {
  const SearchParams p;
  // Behind the robot, on the left: the line's crossing is on the dashed arc (|phi| > 120 deg).
  const Vector3d behind_left(-1.5, 0.4, 0.0);
  const WristTarget a = approachWristTarget(p, behind_left, sideOf(behind_left));
  EXPECT_TRUE(a.clamped);
  EXPECT_LT((a.pos_hf - searchLimitA(p)).norm(), kTol);
  const Vector3d behind_right(-1.0, -0.8, 0.0);
  const WristTarget b = approachWristTarget(p, behind_right, sideOf(behind_right));
  EXPECT_TRUE(b.clamped);
  EXPECT_LT((b.pos_hf - searchLimitB(p)).norm(), kTol);
  // The side the search was on decides, not the object's y: found on the right scan, clamped to B.
  EXPECT_LT((approachWristTarget(p, behind_left, SearchSide::Right).pos_hf - searchLimitB(p)).norm(), kTol);
  // Beside the trunk origin the line misses the circle (it is centred 0.539 m ahead, radius 0.4): clamped.
  EXPECT_TRUE(approachWristTarget(p, Vector3d(0.0, 1.0, 0.0), SearchSide::Left).clamped);
}

TEST(ApproachMotion, TheBaseTurnsToTheObjectAndWalksUntilTheStopDistance) {
  const ApproachParams p;  // stops at 0.7 m
  EXPECT_NEAR(headingError(Vector3d(1, 1, 0)), M_PI / 4, kTol);
  EXPECT_NEAR(headingError(Vector3d(1, -1, 0.5)), -M_PI / 4, kTol);
  // Far and ahead: full speed.
  ApproachCommand c = approachCommand(p, Vector3d(3.0, 0.0, 0.1));
  EXPECT_NEAR(c.vx, p.max_forward_m_s, kTol);
  EXPECT_NEAR(c.yaw_rate, 0.0, kTol);
  EXPECT_FALSE(c.arrived);
  // 0.1 m to go: k * 0.1 = 0.08 m/s.
  c = approachCommand(p, Vector3d(0.8, 0.0, 0.0));
  EXPECT_NEAR(c.vx, 0.08, 1e-12);
  // At the stop distance: stopped and arrived; closer: never backwards.
  c = approachCommand(p, Vector3d(0.7, 0.0, 0.0));
  EXPECT_NEAR(c.vx, 0.0, kTol);
  EXPECT_TRUE(c.arrived);
  EXPECT_NEAR(approachCommand(p, Vector3d(0.5, 0.0, 0.0)).vx, 0.0, kTol);
  // 45 deg to the left: turn left only.
  c = approachCommand(p, Vector3d(2.0, 2.0, 0.0));
  EXPECT_NEAR(c.vx, 0.0, kTol);
  EXPECT_NEAR(c.yaw_rate, p.max_yaw_rate, kTol);
  EXPECT_FALSE(c.arrived);
  // A configurable depth.
  ApproachParams q;
  q.stop_distance_m = 0.9;
  EXPECT_TRUE(approachCommand(q, Vector3d(0.9, 0.0, 0.0)).arrived);
}

// ---- Grasp -----------------------------------------------------------------------------------------------------

TEST(GraspMotion, Eq11PitchesTheBaseTowardTheObject) {
  const Vector3d sh(0.539, 0.0, 0.2228);
  // 0.3 m ahead and 0.3 m below the shoulder: theta = atan(-1) = -45 deg.
  EXPECT_NEAR(graspBasePitch(sh + Vector3d(0.3, 0.1, -0.3), sh), -M_PI / 4, kTol);
  // 0.4 ahead, 0.1 below: atan(-0.25) = -0.24497866 rad.
  EXPECT_NEAR(graspBasePitch(sh + Vector3d(0.4, 0.0, -0.1), sh), -0.24497866312686414, kTol);
  EXPECT_NEAR(graspBasePitch(sh + Vector3d(0.5, 0.0, 0.0), sh), 0.0, kTol);
  EXPECT_NEAR(graspBasePitch(sh + Vector3d(0.2, 0.0, 0.2), sh), M_PI / 4, kTol);
  EXPECT_NEAR(graspBasePitch(sh + Vector3d(-0.2, 0.0, 0.2), sh), 0.0, kTol);  // not in front: no lean
  // locomotion::BaseCommand::pitch is a rotation about +y (base_planner.cpp: R = Rz(yaw) Ry(pitch)), positive
  // nose down: an object below the shoulder asks for a positive command (clamped to the planner's 0.35 rad)...
  EXPECT_NEAR(basePitchCommand(-0.24497866312686414), 0.24497866312686414, kTol);
  EXPECT_NEAR(basePitchCommand(-M_PI / 4), 0.35, kTol);
  EXPECT_NEAR(basePitchCommand(0.2), -0.2, kTol);
  // ...and that rotation puts the object on the leaned x axis seen from the shoulder: Ry(cmd)^T (o - s) has z = 0.
  const Vector3d so(0.4, 0.0, -0.1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(basePitchCommand(graspBasePitch(sh + so, sh)), Vector3d::UnitY())
                                .toRotationMatrix();
  EXPECT_NEAR((R.transpose() * so).z(), 0.0, 1e-12);
  EXPECT_LT(R.col(0).z(), 0.0);  // the nose went down
}

TEST(GraspMotion, FromAboveTheToolPointsDownAndTheFingersCloseAcrossTheApproach) {
  const GraspParams p;  // from above, TCP 0.07 m above the object centre
  const Vector3d obj(0.9, 0.1, 0.1);
  const ArmPose g = graspPose(p, obj);
  EXPECT_LT((g.ee_hf - (obj + Vector3d(0, 0, 0.07))).norm(), kTol);
  EXPECT_NEAR((g.wrist_hf - g.ee_hf).norm(), p.tcp_length_m, kTol);
  EXPECT_LT((g.ee_rot_hf.col(2) - Vector3d(0, 0, -1)).norm(), 1e-12);     // tool axis down
  EXPECT_LT((g.wrist_hf - (g.ee_hf + Vector3d(0, 0, 0.2875))).norm(), 1e-12);  // wrist straight above the TCP
  // Fingers horizontal and across the shoulder-to-object direction.
  const Vector3d x = g.ee_rot_hf.col(0);
  EXPECT_NEAR(x.z(), 0.0, kTol);
  EXPECT_NEAR(x.head<2>().dot((obj - p.shoulder_hf).head<2>()), 0.0, 1e-12);
  EXPECT_LT((g.ee_rot_hf.transpose() * g.ee_rot_hf - Eigen::Matrix3d::Identity()).norm(), kTol);
  // Pre-grasp 0.10 m back along the tool axis (straight up), lift 0.15 m up.
  const ArmPose pre = preGraspPose(p, g);
  EXPECT_LT((pre.ee_hf - g.ee_hf - Vector3d(0, 0, 0.10)).norm(), 1e-12);
  EXPECT_LT((pre.wrist_hf - g.wrist_hf - Vector3d(0, 0, 0.10)).norm(), 1e-12);
  const ArmPose lift = liftPose(p, g);
  EXPECT_LT((lift.ee_hf - g.ee_hf - Vector3d(0, 0, 0.15)).norm(), kTol);
  EXPECT_LT((lift.ee_rot_hf - g.ee_rot_hf).norm(), kTol);
  // Carry: the wrist over the trunk's front on the centre line, the tool and its length kept.
  const ArmPose carry = carryPose(p, lift);
  EXPECT_LT((carry.wrist_hf - Vector3d(0.70, 0.0, lift.wrist_hf.z() + 0.05)).norm(), kTol);
  EXPECT_LT(((carry.ee_hf - carry.wrist_hf) - (lift.ee_hf - lift.wrist_hf)).norm(), kTol);
}

TEST(GraspMotion, FromTheSideTheToolIsHorizontalAlongTheShoulderToObjectLine) {
  GraspParams p;
  p.approach_pitch_rad = 0.0;
  p.grasp_height_m = 0.0;
  const Vector3d obj(1.2, -0.2, 0.1);
  const ArmPose g = graspPose(p, obj);
  const Vector3d d = Vector3d(obj.x() - p.shoulder_hf.x(), obj.y() - p.shoulder_hf.y(), 0).normalized();
  EXPECT_LT((g.ee_rot_hf.col(2) - d).norm(), 1e-12);
  EXPECT_LT((g.ee_hf - obj).norm(), kTol);
  EXPECT_LT((g.wrist_hf - (obj - 0.2875 * d)).norm(), 1e-12);
  // The pre-grasp backs off horizontally toward the robot.
  const ArmPose pre = preGraspPose(p, g);
  EXPECT_LT((pre.ee_hf - (obj - 0.10 * d)).norm(), 1e-12);
}

// A lying object: the fingers close across its axis whatever the axis' direction, the tool turned the lesser way
// from the approach's yaw (of the axis' two directions, the one within 90 deg of it), the TCP at lying height.
TEST(GraspMotion, ALyingObjectIsGraspedAcrossItsAxis) {
  const GraspParams p;
  const Vector3d obj(0.9, 0.1, 0.1);
  const Vector2d approach = (obj - p.shoulder_hf).head<2>().normalized();
  for (double deg = -180; deg < 180; deg += 15) {
    const Vector3d axis(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180), 0);
    const ArmPose g = graspPose(p, obj, axis);
    const Vector3d fingers = g.ee_rot_hf.col(0);
    EXPECT_NEAR(fingers.dot(axis), 0.0, 1e-12) << deg;  // they close across the axis
    EXPECT_NEAR(fingers.z(), 0.0, 1e-12) << deg;
    EXPECT_LT((g.ee_rot_hf.col(2) - Vector3d(0, 0, -1)).norm(), 1e-12) << deg;
    // The tool's yaw (its y axis in the plane, along the object) within 90 deg of the approach's.
    const Vector2d along(fingers.y(), -fingers.x());
    EXPECT_GE(along.dot(approach), -1e-12) << deg;
    EXPECT_LT((g.ee_hf - (obj + Vector3d(0, 0, p.lying_grasp_height_m))).norm(), kTol) << deg;
  }
  // An upright object (no axis) keeps the upright grasp.
  EXPECT_LT((graspPose(p, obj, Vector3d::Constant(NAN)).ee_hf - graspPose(p, obj).ee_hf).norm(), 1e-15);
}
