// The room's furniture and objects as bodies of primitive geoms (room_scene.h), with the sizes they have in a
// home: a stool's 0.34 m seat on three legs, a 1.2 x 0.7 m table at 0.75 m, a chair (0.45 m seat, a back), a
// wall segment, boxes, 330 ml cans, cups. Colours keep off the target's blue hue band (OpenCV 100-130) unless the
// body is the distractor, which takes the target's.
#pragma once

#include "sim/room/room_scene.h"

namespace sag::sim {

inline const Eigen::Vector2d kTableHalf = {0.60, 0.35};  // the table top's half-extents [m]
constexpr double kTableTop = 0.75;                      // [m]

RoomBody stool(const Eigen::Vector3d& at, double seat_height_m);  // named "stool": the arena's support
RoomBody table075(const Eigen::Vector3d& at, double yaw);       // named "stool" too: it replaces the stool
double supportTop(const RoomBody& support);                     // the height the target stands on [m]

RoomBody box(const std::string& name, const Eigen::Vector3d& at, double yaw, const Eigen::Vector3d& half);
RoomBody chair(const std::string& name, const Eigen::Vector3d& at, double yaw);
RoomBody wall(const std::string& name, const Eigen::Vector3d& at, double yaw, double half_length, double height);

// On the table: kind 0 a can, 1 a box, 2 a cup; colour an index into the non-blue palette.
RoomBody tableObject(int kind, int index, int colour);
// The target's colour on another shape (a bottle's or a can's: a box; a box's: a bottle-sized cylinder).
RoomBody distractorOf(const TargetSpec& target, const std::string& name);
double objectHalfHeight(const RoomBody& b);  // a free body standing on its base [m]

// The target's geoms, in its body frame (upright: its axis along z).
std::vector<RoomGeom> targetGeoms(const TargetSpec& t);

}  // namespace sag::sim
