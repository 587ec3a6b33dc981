// Shared set-up of a scenario's world: initial robot state, furniture, objects, pushes.
#pragma once

#include "app/scenario.h"
#include "sim/world.h"

namespace sag::app {

inline void setUpWorld(const Scenario& s, sim::World& world) {
  world.setStaticBodyPosition("stool", Eigen::Vector3d(s.stool_xy.x(), s.stool_xy.y(), 0.0));
  world.setFreeBodyPosition("bottle", s.bottle_position);
  world.setBasePose(s.base_position, s.base_yaw_rad);
  world.setJointPositions(s.q_init);
  for (const auto& p : s.pushes) world.addPush(p);
  world.forward();
}

}  // namespace sag::app
