// Small frame/rotation helpers shared by the controllers (no robot knowledge here).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace sag {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// [v]x such that skew(a) * b = a x b.
inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

inline Mat3 rotZ(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

// Heading of a body: yaw of its x axis projected on the ground plane.
inline double headingOf(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Roll, pitch of a rotation written as Rz(yaw) Ry(pitch) Rx(roll).
inline double pitchOf(const Mat3& R) { return std::asin(std::clamp(-R(2, 0), -1.0, 1.0)); }
inline double rollOf(const Mat3& R) { return std::atan2(R(2, 1), R(2, 2)); }

// Angle between the body z axis and the world z axis [rad].
inline double tiltOf(const Mat3& R) { return std::acos(std::clamp(R(2, 2), -1.0, 1.0)); }

inline double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// A heading followed through +-pi (a base turning by more than half a turn): step() gives the change since the
// last call, wrapped, and adds it to unwrapped().
class AngleUnwrapper {
 public:
  void reset(double a) { prev_ = unwrapped_ = a; }
  double step(double a) {
    const double d = wrapAngle(a - prev_);
    prev_ = a;
    unwrapped_ += d;
    return d;
  }
  double unwrapped() const { return unwrapped_; }

 private:
  double prev_ = 0, unwrapped_ = 0;
};

// Rotation error e with R_des = exp([e]x) R (axis-angle, in the frame both rotations are expressed in).
inline Vec3 rotationError(const Mat3& R_des, const Mat3& R) {
  const Eigen::AngleAxisd aa(R_des * R.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace sag
