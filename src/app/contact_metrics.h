// The robot's collisions with the room (issue 27), for summary.json's "contacts" block: how often its trunk, legs
// or arm touched furniture, obstacles, walls or people (robot_obstacle: episodes, a run of touching ticks each;
// and ticks) and the objects on a table (robot_clutter), and the first obstacle contact's bodies and time. The
// `no_collision` check fails a run with any robot_obstacle episode.
#pragma once

#include <string>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include "app/tick_record.h"

namespace sag::app {

class ContactMetrics {
 public:
  explicit ContactMetrics(const mjModel* m) : m_(m) {}
  void onTick(const TickRecord& r);
  nlohmann::json summary() const;
  bool collided() const { return obstacle_episodes_ > 0; }

 private:
  const mjModel* m_;
  long obstacle_episodes_ = 0, obstacle_ticks_ = 0, clutter_episodes_ = 0;
  bool obstacle_on_ = false, clutter_on_ = false;
  double first_t_ = -1;
  std::string first_robot_, first_other_;
};

}  // namespace sag::app
