// navigation_map.png (issue 27): the robot's obstacle map at the end of a run, for a person to look at: what it
// saw of the floor (white; grey: never seen), its obstacles (black) and their margins (tan: where the footprint's
// centre may not go), the last path (blue), where it believes it walked (green) and where it was (thin dark
// green, the simulator's truth), the object's last sighting (a red dot), and the room's bodies as the simulator
// placed them (red circles: their footprints, for comparison). 1 px = 1 cm; x (forward) to the right, y up.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "app/tick_record.h"
#include "robot/navigation/navigator.h"
#include "sim/room/room_scene.h"

namespace sag::app {

class NavigationTrace {
 public:
  NavigationTrace() { est_.reserve(4096), truth_.reserve(4096); }
  void onTick(const TickRecord& r);  // keeps the base every 0.1 s
  const std::vector<Eigen::Vector2d>& estimated() const { return est_; }
  const std::vector<Eigen::Vector2d>& truth() const { return truth_; }

 private:
  std::vector<Eigen::Vector2d> est_, truth_;
  double next_t_ = 0;
};

// False, with `error`, when the image cannot be written. room: nullptr when the scenario has no generated room.
bool writeNavigationMap(const std::string& png_path, const navigation::Navigator& nav, const NavigationTrace& trace,
                        const Eigen::Vector3d& object_seen, const sim::RoomScene* room, std::string* error);

}  // namespace sag::app
