#include "robot/behavior/script_behaviour.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"

namespace sag::behavior {

ScriptBehaviour::ScriptBehaviour(const ScriptParams& p, const arm::ArmReference& home, EventQueue& events)
    : p_(p), home_(home), events_(events) {
  home_.wrist_mode = p.wrist_mode;
  ref_.arm = home_;
  ref_.base = p.command;
}

void ScriptBehaviour::armTask(double t) {
  ref_.arm = home_;
  ref_.arm.gripper = p_.gripper_close ? arm::GripperCommand::Close : arm::GripperCommand::Open;
  if (p_.arm_task == ArmTask::Circle) {
    // The end-effector circles the wrist point in the plane normal to its home direction, at constant
    // distance from the wrist (what three wrist joints can do).
    const Eigen::Vector3d d = home_.ee_pos_hf - home_.wrist_pos_hf;
    const Eigen::Vector3d ax = d.normalized();
    const Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(ax).normalized();  // horizontal, left
    const Eigen::Vector3d e2 = ax.cross(e1);                                     // up
    const double r = std::min(p_.circle_radius_m, 0.5 * d.norm());
    const double w = 2.0 * M_PI / p_.circle_period_s;
    const double along = std::sqrt(d.squaredNorm() - r * r);
    ref_.arm.ee_pos_hf = home_.wrist_pos_hf + along * ax + r * (std::cos(w * t) * e1 + std::sin(w * t) * e2);
    ref_.arm.ee_vel_hf = r * w * (-std::sin(w * t) * e1 + std::cos(w * t) * e2);
  }
}

const References& ScriptBehaviour::tick(const RobotModel& model, const RobotState&, const vision::PerceptionOut&,
                                        double t) {
  const bool stopped = p_.gait_stop_s >= 0 && t >= p_.gait_stop_s;
  ref_.trot = p_.gait_start_s >= 0 && t >= p_.gait_start_s && !stopped;
  if (ref_.trot && !trot_reported_) {
    trot_reported_ = true;
    events_.push(t, "gait_start");
  }
  if (trot_reported_ && stopped && !stop_reported_) {
    stop_reported_ = true;
    events_.push(t, "gait_stop_requested");
  }
  // Heading, unwrapped, for the turn task.
  const double yaw = model.heading();
  if (!yaw_init_) {
    yaw_start_ = yaw;
    yaw_.reset(yaw);
    yaw_init_ = true;
  }
  yaw_.step(yaw);

  ref_.base = locomotion::BaseCommand{};
  ref_.base.height = p_.command.height;
  ref_.base.pitch = p_.command.pitch;
  if (t >= p_.command_start_s && !stopped) {
    ref_.base.vx = p_.command.vx;
    ref_.base.vy = p_.command.vy;
    ref_.base.yaw_rate = p_.command.yaw_rate;
    if (p_.yaw_delta_rad != 0) {
      // Turn task: a P law on the remaining heading change, saturated at the yaw-rate limit.
      const double remaining = yaw_start_ + p_.yaw_delta_rad - yaw_.unwrapped();
      const double max_rate = std::fabs(p_.command.yaw_rate) > 0 ? std::fabs(p_.command.yaw_rate) : p_.max_yaw_rate;
      ref_.base.yaw_rate = std::clamp(1.5 * remaining, -max_rate, max_rate);
    }
  }
  armTask(t);
  ref_.visual_servo = p_.visual_servo && t >= p_.visual_servo_start_s;
  return ref_;
}

}  // namespace sag::behavior
