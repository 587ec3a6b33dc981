#include "app/contact_metrics.h"

namespace sag::app {

void ContactMetrics::onTick(const TickRecord& r) {
  const sim::RobotContacts& c = r.contacts;
  const bool obstacle = c.obstacle > 0, clutter = c.clutter > 0;
  obstacle_episodes_ += obstacle && !obstacle_on_;
  obstacle_ticks_ += obstacle;
  clutter_episodes_ += clutter && !clutter_on_;
  if (obstacle && first_t_ < 0) {
    first_t_ = r.t_s;
    const char* a = mj_id2name(m_, mjOBJ_BODY, c.robot_body);
    const char* b = mj_id2name(m_, mjOBJ_BODY, c.other_body);
    first_robot_ = a ? a : "?";
    first_other_ = b ? b : "the room's walls";
  }
  obstacle_on_ = obstacle;
  clutter_on_ = clutter;
}

nlohmann::json ContactMetrics::summary() const {
  nlohmann::json j = {{"robot_obstacle", obstacle_episodes_},
                      {"robot_obstacle_ticks", obstacle_ticks_},
                      {"robot_clutter", clutter_episodes_}};
  if (first_t_ >= 0) j["first_robot_obstacle"] = {{"t_s", first_t_}, {"robot", first_robot_}, {"other", first_other_}};
  return j;
}

}  // namespace sag::app
