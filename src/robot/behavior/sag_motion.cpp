#include "robot/behavior/sag_motion.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"

namespace sag::behavior {

namespace {
// Minimum-jerk profile s(t/T) in [0, 1] and its time derivative.
void minJerk(double t, double T, double& s, double& s_dot) {
  if (T <= 0) {
    s = 1;
    s_dot = 0;
    return;
  }
  const double x = std::clamp(t / T, 0.0, 1.0);
  s = x * x * x * (10 - 15 * x + 6 * x * x);
  s_dot = 30 * x * x * (1 - x) * (1 - x) / T;
}
}  // namespace

Eigen::Matrix3d toolRotation(double yaw, double pitch_down) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch_down), sp = std::sin(pitch_down);
  Eigen::Matrix3d R;
  R.col(2) = Eigen::Vector3d(cp * cy, cp * sy, -sp);  // tool axis
  R.col(0) = Eigen::Vector3d(-sy, cy, 0);             // finger axis, horizontal
  R.col(1) = R.col(2).cross(R.col(0));
  return R;
}

ArmPoseRef blendPoses(const ArmPose& a, const ArmPose& b, double t, double T) {
  double s = 0, s_dot = 0;
  minJerk(t, T, s, s_dot);
  const Eigen::AngleAxisd turn(b.ee_rot_hf * a.ee_rot_hf.transpose());  // a -> b about one axis (HF)
  const Eigen::Matrix3d R = Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix() * a.ee_rot_hf;
  const Eigen::Vector3d w = turn.angle() * s_dot * turn.axis();  // angular velocity, HF
  const Eigen::Vector3d tool_hf = (a.ee_hf - a.wrist_hf).norm() * R.col(2);
  ArmPoseRef r;
  r.pose.wrist_hf = a.wrist_hf + s * (b.wrist_hf - a.wrist_hf);
  r.pose.ee_rot_hf = R;
  r.pose.ee_hf = r.pose.wrist_hf + tool_hf;
  r.wrist_vel_hf = s_dot * (b.wrist_hf - a.wrist_hf);
  r.ee_vel_hf = r.wrist_vel_hf + w.cross(tool_hf);
  return r;
}

arm::ArmReference cartesianReference(const ArmPoseRef& r, arm::GripperCommand gripper) {
  arm::ArmReference ref;
  ref.wrist_pos_hf = r.pose.wrist_hf;
  ref.wrist_vel_hf = r.wrist_vel_hf;
  ref.wrist_mode = arm::WristMode::Cartesian;
  ref.ee_pos_hf = r.pose.ee_hf;
  ref.ee_vel_hf = r.ee_vel_hf;
  ref.ee_rot_hf = r.pose.ee_rot_hf;
  ref.gripper = gripper;
  return ref;
}

// ---- Search ----------------------------------------------------------------------------------------------------

Eigen::Vector3d searchWristPoint(const SearchParams& p, double phi) {
  // Sec. III-A: a circle about the arm base (its J1 axis), at a fixed height.
  return Eigen::Vector3d(p.arm_base_hf.x() + p.wrist_radius_m * std::cos(phi),
                         p.arm_base_hf.y() + p.wrist_radius_m * std::sin(phi), p.wrist_height_m);
}

Eigen::Vector3d searchWristVelocity(const SearchParams& p, double phi, double phi_dot) {
  return p.wrist_radius_m * phi_dot * Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0);
}

double searchLimitAngle(const SearchParams& p, SearchSide side) {
  return side == SearchSide::Left ? p.limit_a_rad : -p.limit_b_rad;
}
Eigen::Vector3d searchLimitA(const SearchParams& p) { return searchWristPoint(p, p.limit_a_rad); }
Eigen::Vector3d searchLimitB(const SearchParams& p) { return searchWristPoint(p, -p.limit_b_rad); }

bool onSearchArc(const SearchParams& p, double phi) {
  const double a = std::remainder(phi, 2 * M_PI);
  return a >= -p.limit_b_rad && a <= p.limit_a_rad;
}

ArmPoseRef searchCirclePose(const SearchParams& p, double phi, double phi_dot) {
  ArmPoseRef r;
  r.pose.wrist_hf = searchWristPoint(p, phi);
  r.pose.ee_rot_hf = toolRotation(phi, p.ee_pitch_rad);  // pointing outward
  const Eigen::Vector3d tool = p.ee_radius_m * r.pose.ee_rot_hf.col(2);
  r.pose.ee_hf = r.pose.wrist_hf + tool;
  r.wrist_vel_hf = searchWristVelocity(p, phi, phi_dot);
  r.ee_vel_hf = r.wrist_vel_hf + Eigen::Vector3d(0, 0, phi_dot).cross(tool);
  return r;
}

double backwardScanDuration(const SearchParams& p, SearchSide side) {
  const double start = side == SearchSide::Left ? p.limit_a_rad : p.limit_b_rad;
  return std::fabs(p.ee_scan_end_rad - start) / p.ee_scan_rate_rad_s;
}

ArmPoseRef backwardScan(const SearchParams& p, SearchSide side, double phase) {
  const double sign = side == SearchSide::Left ? 1.0 : -1.0;
  const double start = side == SearchSide::Left ? p.limit_a_rad : p.limit_b_rad;
  const double range = p.ee_scan_end_rad - start;  // |yaw| goes from start to ee_scan_end
  const double s = std::clamp(phase, 0.0, 1.0);
  const bool moving = phase >= 0.0 && phase < 1.0;
  // Sec. III-A: the tool yaws about the wrist from outward to backward, roll and pitch fixed.
  const double yaw = sign * (start + s * range);
  const double yaw_rate = moving ? sign * std::copysign(p.ee_scan_rate_rad_s, range) : 0.0;
  ArmPoseRef r;
  r.pose.wrist_hf = searchWristPoint(p, sign * start);
  r.pose.ee_rot_hf = toolRotation(yaw, p.ee_pitch_rad);
  const Eigen::Vector3d tool = p.ee_radius_m * r.pose.ee_rot_hf.col(2);
  r.pose.ee_hf = r.pose.wrist_hf + tool;
  r.ee_vel_hf = Eigen::Vector3d(0, 0, yaw_rate).cross(tool);
  return r;
}

double searchReachMargin(const SearchParams& p, double wrist_reach_m) {
  // The farthest circle point from the shoulder: along the horizontal offset of the shoulder from the centre.
  const Eigen::Vector2d off = p.arm_base_hf.head<2>() - p.shoulder_hf.head<2>();
  const double horizontal = off.norm() + p.wrist_radius_m;
  const double vertical = p.wrist_height_m - p.shoulder_hf.z();
  return std::hypot(horizontal, vertical) - wrist_reach_m;
}

bool searchCircleReachable(const SearchParams& p, double wrist_reach_m) {
  return searchReachMargin(p, wrist_reach_m) < 0;
}

// ---- Approach --------------------------------------------------------------------------------------------------

SearchSide sideOf(const Eigen::Vector3d& object_hf) {
  return object_hf.y() >= 0 ? SearchSide::Left : SearchSide::Right;
}

WristTarget approachWristTarget(const SearchParams& p, const Eigen::Vector3d& object_hf, SearchSide side) {
  WristTarget t;
  const Eigen::Vector2d o = object_hf.head<2>();
  const Eigen::Vector2d c = p.arm_base_hf.head<2>();
  bool found = false;
  if (o.norm() > 1e-9) {
    // Sec. III-B: |lambda u - c| = R along the ray u from the trunk origin; the crossing farthest along the
    // ray is the one on the object's side of the circle.
    const Eigen::Vector2d u = o / o.norm();
    const double b = u.dot(c), disc = b * b - (c.squaredNorm() - p.wrist_radius_m * p.wrist_radius_m);
    if (disc >= 0) {
      const double lambda = b + std::sqrt(disc);
      if (lambda >= 0) {
        const Eigen::Vector2d x = lambda * u - c;
        t.phi = std::atan2(x.y(), x.x());
        found = onSearchArc(p, t.phi);
      }
    }
  }
  if (!found) {
    t.phi = searchLimitAngle(p, side);
    t.clamped = true;
  }
  t.pos_hf = searchWristPoint(p, t.phi);
  return t;
}

double headingError(const Eigen::Vector3d& object_hf) { return std::atan2(object_hf.y(), object_hf.x()); }

ApproachCommand approachCommand(const ApproachParams& p, const Eigen::Vector3d& object_hf) {
  ApproachCommand c;
  const double e = headingError(object_hf);
  const double d = object_hf.head<2>().norm();
  c.yaw_rate = std::clamp(p.k_yaw * e, -p.max_yaw_rate, p.max_yaw_rate);
  if (std::fabs(e) <= p.max_walk_heading_error_rad) {
    c.vx = std::clamp(p.k_forward * (d - p.stop_distance_m), 0.0, p.max_forward_m_s);
  }
  c.arrived = std::fabs(d - p.stop_distance_m) <= p.arrive_tolerance_m && std::fabs(e) <= p.max_walk_heading_error_rad;
  return c;
}

PathWalkCommand pathWalkCommand(const PathWalkParams& p, const Eigen::Vector2d& lookahead_hf,
                                const Eigen::Vector2d& object_hf) {
  PathWalkCommand c;
  const double n = lookahead_hf.norm();
  if (!(n > 1e-6) || !object_hf.allFinite()) return c;
  const double walk = std::atan2(lookahead_hf.y(), lookahead_hf.x());
  const double view = std::atan2(object_hf.y(), object_hf.x());
  const double off = std::clamp(wrapAngle(view - walk), -p.max_view_offset_rad, p.max_view_offset_rad);
  c.heading_error = wrapAngle(walk + off);
  c.yaw_rate = std::clamp(p.heading_gain * c.heading_error, -p.max_yaw_rate, p.max_yaw_rate);
  Eigen::Vector2d v = lookahead_hf * (p.speed_mps / n);
  if (std::fabs(v.y()) > p.max_vy_mps) v *= p.max_vy_mps / std::fabs(v.y());
  c.vx = v.x();
  c.vy = v.y();
  return c;
}

// ---- Grasp -----------------------------------------------------------------------------------------------------

double graspBasePitch(const Eigen::Vector3d& object_base, const Eigen::Vector3d& shoulder_base) {
  const Eigen::Vector3d so = object_base - shoulder_base;
  if (so.x() <= 1e-9) return 0.0;
  return std::atan(so.z() / so.x());  // eq. 11
}

double basePitchCommand(double theta_b, double max_pitch_rad) {
  // Eq. 11 leans the trunk's x axis toward the object: up for theta > 0, i.e. a negative BaseCommand::pitch.
  return std::clamp(-theta_b, -max_pitch_rad, max_pitch_rad);
}

double approachYaw(const GraspParams& p, const Eigen::Vector3d& object_hf) {
  const Eigen::Vector2d d = object_hf.head<2>() - p.shoulder_hf.head<2>();
  return std::atan2(d.y(), d.x());
}

ArmPose graspPose(const GraspParams& p, const Eigen::Vector3d& object_hf, const Eigen::Vector3d& axis_hf,
                  double yaw_hf) {
  ArmPose g;
  double yaw = std::isfinite(yaw_hf) ? yaw_hf : approachYaw(p, object_hf);
  const bool lying = axis_hf.head<2>().allFinite() && axis_hf.head<2>().norm() > 1e-6;
  if (lying) {  // the finger axis (toolRotation's x) across the object's axis: the yaw along it
    const double along = std::atan2(axis_hf.y(), axis_hf.x());
    yaw = along + M_PI * std::round((yaw - along) / M_PI);  // of along and along + pi, the nearer
  }
  g.ee_rot_hf = toolRotation(yaw, p.approach_pitch_rad);
  g.ee_hf = object_hf + Eigen::Vector3d(0, 0, lying ? p.lying_grasp_height_m : p.grasp_height_m);
  g.wrist_hf = g.ee_hf - p.tcp_length_m * g.ee_rot_hf.col(2);
  return g;
}

ArmPose preGraspPose(const GraspParams& p, const ArmPose& grasp) {
  ArmPose g = grasp;
  const Eigen::Vector3d back = -p.pregrasp_back_m * grasp.ee_rot_hf.col(2);
  g.wrist_hf += back;
  g.ee_hf += back;
  return g;
}

ArmPose liftPose(const GraspParams& p, const ArmPose& grasp) {
  ArmPose g = grasp;
  g.wrist_hf.z() += p.lift_m;
  g.ee_hf.z() += p.lift_m;
  return g;
}

ArmPose carryPose(const GraspParams& p, const ArmPose& lift) {
  ArmPose g = lift;
  g.wrist_hf = Eigen::Vector3d(p.carry_wrist_x_m, 0.0, lift.wrist_hf.z() + p.carry_raise_m);
  g.ee_hf = g.wrist_hf + (lift.ee_hf - lift.wrist_hf);
  return g;
}

}  // namespace sag::behavior
