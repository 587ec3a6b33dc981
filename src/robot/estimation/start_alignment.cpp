#include "robot/estimation/start_alignment.h"

#include <cmath>

namespace sag::estimation {

BasePose poseOnFeet(const std::array<Eigen::Vector3d, kNumLegs>& feet_trunk, double foot_radius_m,
                    const StartPose& start) {
  // The feet's plane: its normal is the scatter's least direction, taken pointing from the feet to the trunk.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& f : feet_trunk) centre += f / kNumLegs;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& f : feet_trunk) scatter += (f - centre) * (f - centre).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d n = eig.eigenvectors().col(0);  // eigenvalues ascending
  if (n.dot(-centre) < 0) n = -n;
  // R = Rz(yaw) Ry(pitch) Rx(roll) takes n to the world's up: R^T z = (-sin p, cos p sin r, cos p cos r) = n.
  const double pitch = std::atan2(-n.x(), std::hypot(n.y(), n.z()));
  const double roll = std::atan2(n.y(), n.z());
  BasePose out;
  out.quat = Eigen::AngleAxisd(start.yaw_rad, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d centre_world = out.quat * centre;  // from the trunk origin
  out.pos = Eigen::Vector3d(start.xy_m.x(), start.xy_m.y(), foot_radius_m - centre_world.z());
  return out;
}

}  // namespace sag::estimation
