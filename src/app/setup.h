// Shared set-up of a scenario's world: the world's faults (model mismatch, floor friction, kicks), initial robot
// state, furniture, objects, pushes, object moves.
#pragma once

#include "app/scenario.h"
#include "sim/world.h"

namespace sag::app {

inline void setUpWorld(const Scenario& s, sim::World& world) {
  const SimSetup& sim = s.sim;
  const FaultSetup& faults = sim.faults;
  if (faults.model.active()) world.perturbModel(faults.model);  // first: the kicks' force needs the world's mass
  if (faults.floor_friction > 0) world.setFloorFriction(faults.floor_friction);
  for (const auto& k : faults.kicks) world.addKick(k);
  world.setStaticBodyPosition("stool", Eigen::Vector3d(sim.stool_xy.x(), sim.stool_xy.y(), 0.0));
  world.setStaticBodyPosition("stool2", Eigen::Vector3d(sim.stool2_xy.x(), sim.stool2_xy.y(), 0.0));
  world.setFreeBodyPosition("bottle", sim.bottle_position);
  // The distractor exists in models/scene_arena.xml; another scene needs it only when it is enabled.
  if (sim.distractor_enabled || mj_name2id(world.model(), mjOBJ_BODY, "distractor") >= 0) {
    world.setStaticBodyPosition("distractor", sim.distractor_position);
  }
  world.setBasePose(sim.base_position, sim.base_yaw_rad);
  world.setJointPositions(sim.q_init);
  for (const auto& p : sim.pushes) world.addPush(p);
  for (const auto& m : sim.object_moves) world.addObjectMove(m);
  if (!sim.people.empty() || !sim.throws.empty()) world.addPeople(sim.people, sim.throws);
  world.forward();
}

}  // namespace sag::app
