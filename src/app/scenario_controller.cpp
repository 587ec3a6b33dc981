#include "app/scenario_controller.h"

#include <cmath>

#include "common/math.h"

namespace sag::app {

ScenarioController::ScenarioController(const Scenario& s, RobotModel& model) : s_(s) {
  events_.reserve(16);
  if (s.controller == "posture") {
    posture_ = std::make_unique<locomotion::PostureController>(s.posture);
    return;
  }
  locomotion::LocomotionParams p = s.locomotion;
  p.nominal_feet_hf = locomotion::nominalFeet(model, s.q_init);
  loco_ = std::make_unique<locomotion::LocomotionController>(p);
  cmd_.height = s.command.height;
}

ActuatorVector ScenarioController::tick(const RobotModel& model, const RobotState& st, double dt) {
  if (posture_) return posture_->compute(model, st);
  const double t = st.time_s;
  if (!started_ && s_.gait_start_s >= 0 && t >= s_.gait_start_s) {
    loco_->startGait();
    started_ = true;
    events_.push_back({t, "gait_start"});
  }
  if (started_ && !stopped_ && s_.gait_stop_s >= 0 && t >= s_.gait_stop_s) {
    loco_->stopGait();
    stopped_ = true;
    events_.push_back({t, "gait_stop_requested"});
  }
  // Heading, unwrapped, for the turn task.
  const double yaw = model.heading();
  if (!yaw_init_) {
    yaw_start_ = yaw_unwrapped_ = yaw_prev_ = yaw;
    yaw_init_ = true;
  }
  yaw_unwrapped_ += wrapAngle(yaw - yaw_prev_);
  yaw_prev_ = yaw;

  cmd_ = locomotion::BaseCommand{};
  cmd_.height = s_.command.height;
  cmd_.pitch = s_.command.pitch;
  if (t >= s_.command_start_s && !stopped_) {
    cmd_.vx = s_.command.vx;
    cmd_.vy = s_.command.vy;
    cmd_.yaw_rate = s_.command.yaw_rate;
    if (s_.yaw_delta_rad != 0) {
      // Turn task: a P law on the remaining heading change, saturated at the yaw-rate limit.
      const double remaining = yaw_start_ + s_.yaw_delta_rad - yaw_unwrapped_;
      const double max_rate = std::fabs(s_.command.yaw_rate) > 0 ? std::fabs(s_.command.yaw_rate)
                                                                 : loco_->planner().limits().max_yaw_rate;
      cmd_.yaw_rate = std::clamp(1.5 * remaining, -max_rate, max_rate);
    }
  }
  const ActuatorVector tau = loco_->update(model, st, cmd_, dt);
  if (loco_->supervisor().tripped() && !tripped_reported_) {
    tripped_reported_ = true;
    events_.push_back({t, "supervisor_damping: " + std::string(locomotion::toString(loco_->supervisor().reason()))});
  }
  return tau;
}

}  // namespace sag::app
