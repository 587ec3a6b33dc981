// The robot's collisions with its surroundings, for the metrics (contacts.robot_obstacle, issue 27): which geom
// of the scene is what, and this step's contacts between the robot's trunk, legs or arm (not the gripper, whose
// job is to touch) and furniture, obstacles, walls or people ("obstacle"), or the objects on a table ("clutter").
// The floor, the target and the robot's own geoms are neither. Truth for the harness: the robot never sees it.
#pragma once

#include <vector>

#include <mujoco/mujoco.h>

namespace sag::sim {

struct RobotContacts {
  int obstacle = 0, clutter = 0;          // contacts at this step
  int robot_body = -1, other_body = -1;   // the first obstacle contact's bodies (-1: none)
};

class ContactClasses {
 public:
  // (the model, the trunk's body, a gripper finger's body: its parent's subtree is the gripper).
  ContactClasses(const mjModel* m, int trunk_body, int finger_body);
  RobotContacts count(const mjData* d) const;

 private:
  enum Class : unsigned char { kOther, kRobot, kObstacle, kClutter };
  std::vector<unsigned char> geom_class_;
  std::vector<int> geom_body_;
};

}  // namespace sag::sim
