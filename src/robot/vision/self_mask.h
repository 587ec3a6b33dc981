// The eye-in-hand camera's view of its own gripper: the pixels where the open gripper (its fingers, base and the
// camera's bracket, rigid to the camera) is rendered but too near for the depth imager, which reads 0 there as it
// does for a hole or the far background. The robot knows this from its own model, as a self-filter does (ROS
// robot_self_filter): each pixel's ray is cast at set-up against the geoms carried with the camera, posed by the
// model's kinematics with the fingers open. The segmentation takes a pixel of the mask as a surface in front of
// whatever it borders (vision/segmentation.h, occluded blobs). The rest of the robot (trunk, legs, upper arm)
// moves relative to the camera and has a valid depth where it occludes (0.4 m and more from the camera).
#pragma once

#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

#include "robot/vision/camera_model.h"

namespace sag::vision {

// width x height bytes, row-major, 255 where the open gripper is seen at a z-depth in [K.near_m, min_depth_m)
// (drawn, no depth), else 0. The geoms are those rendered by default (groups 0-2) of the bodies in the subtree of
// the camera body's parent; the limited joints of that subtree (the fingers' slides, 0 = closed, and the parent's
// own joint, which moves the camera with it) are set to the upper end of their range (open), the others to qpos0
// (they do not move the subtree relative to the camera).
std::vector<uint8_t> gripperSelfMask(const mjModel* m, int cam_id, const CameraIntrinsics& K, double min_depth_m);

}  // namespace sag::vision
