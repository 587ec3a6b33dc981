// A generated room into the scenario (scene.generate): drawn from the run's seed, written as the scene's MJCF, and
// its support, target and person handed to the world's set-up like a hand-written scenario's.
#include <cmath>

#include "app/scenario_tables.h"
#include "sim/room/room_furniture.h"
#include "sim/room/room_mjcf.h"

namespace sag::app {

void deriveRoom(const Config& c, Scenario& s) {
  SimSetup& sim = s.sim;
  sim::RoomParams& p = sim.room;
  if (!p.enabled) {
    if (sim.target_kind != "bottle") {
      throw InputError(c.origin("objects.target") + ": key 'objects.target': '" + sim.target_kind +
                       "' needs a generated room (scene.generate: true); the arena's target is the bottle");
    }
    return;
  }
  p.any_category = sim.room_category == "any";
  if (!p.any_category) sim::roomCategoryFrom(sim.room_category, p.category);
  p.target.kind = sim.target_kind == "can" ? sim::TargetKind::Can
                  : sim.target_kind == "box" ? sim::TargetKind::Box : sim::TargetKind::Bottle;
  if (p.distance_m.x() > p.distance_m.y()) {
    throw InputError(c.origin("scene.distance_m") + ": key 'scene.distance_m': expected [near, far] with near <= far");
  }
  try {
    sim.room_scene = sim::generateRoom(p, sim.seed);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("scene (seed ") + std::to_string(sim.seed) + "): " + e.what());
  }
  const sim::RoomScene& room = sim.room_scene;
  const std::string folder = sim::roomSceneFolder();
  sim.scene_path = sim::writeRoomScene(sim::roomMjcf(room, sim.scene_path, folder), folder);
  sim.stool_xy = room.support.pos.head<2>();
  sim.bottle_position = room.target_pos;
  sim.bottle_rot = Eigen::AngleAxisd(room.target_yaw, Eigen::Vector3d::UnitZ());
  if (room.target_lying) sim.bottle_rot = sim.bottle_rot * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX());
  if (room.person.present) {
    sim::PersonScript person;
    person.name = "person2";
    person.body.push_back({0.0, room.person.xy.x(), room.person.xy.y(), room.person.yaw});
    person.hand.push_back({});
    person.hand.back().pos = {0.0, -0.215, 0.82};  // the hand hangs at the side (models/scene_arena.xml)
    sim.people.push_back(person);
  }
  // The robot's perception knows the target it looks for (its size at its depth).
  s.robot.perception.object_radius_m = room.target.radius();
  s.robot.perception.object_height_m = room.target.size_m.z();
  s.robot.behaviour.tree.sag.grasp.object_width_m = std::min(room.target.size_m.x(), room.target.size_m.y());
}

nlohmann::json roomSummary(const sim::RoomScene& r) {
  nlohmann::json bodies = nlohmann::json::array();
  for (const auto& b : r.bodies) bodies.push_back({{"name", b.name}, {"role", b.role}, {"kind", b.kind}});
  return {{"name", r.name},
          {"category", sim::toString(r.category)},
          {"variant", r.variant},
          {"target", {{"kind", sim::toString(r.target.kind)},
                      {"position_m", {r.target_pos.x(), r.target_pos.y(), r.target_pos.z()}},
                      {"lying", r.target_lying},
                      {"distance_m", r.target_pos.head<2>().norm()},
                      {"bearing_deg", std::atan2(r.target_pos.y(), r.target_pos.x()) * 180 / M_PI}}},
          {"support", {{"kind", r.support.kind}, {"top_m", sim::supportTop(r.support)}}},
          {"bodies", bodies},
          {"person", r.person.present},
          {"light", {{"intensity", r.light.intensity}, {"tint", r.light.tint_name}}}};
}

}  // namespace sag::app
