// The base's pose at the start, before the odometry runs: a robot standing on a flat floor (the odometry frame's
// z = 0) is registered once on its map (x, y and yaw given); its roll, pitch and height come from its own legs:
// the plane through the four feet's centres is a foot radius above the floor.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/model/robot_layout.h"

namespace sag::estimation {

struct StartPose {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  // the trunk origin's x, y in the odometry frame [m]
  double yaw_rad = 0;                              // the trunk's heading in the odometry frame [rad]
};

struct BasePose {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();  // odometry <- trunk
};

// (the feet's centres in the trunk frame [m], the feet's radius [m], the registration) => the trunk's pose.
BasePose poseOnFeet(const std::array<Eigen::Vector3d, kNumLegs>& feet_trunk, double foot_radius_m,
                    const StartPose& start);

}  // namespace sag::estimation
