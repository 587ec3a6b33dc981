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
  arm_ = std::make_unique<arm::ArmController>(s.arm);
  home_ = arm::homeReference(model, s.q_init);
  home_.wrist_pos_hf += s.wrist_offset_hf;
  home_.ee_pos_hf += s.wrist_offset_hf;
  home_.wrist_mode = s.wrist_mode;
  arm_ref_ = home_;
  if (s.camera_enabled) {
    segmenter_ = std::make_unique<vision::ColorSegmenter>(s.segmentation, s.camera_width, s.camera_height);
    const int cam = mj_name2id(model.mjmodel(), mjOBJ_CAMERA, kCameraName);
    K_ = vision::cameraIntrinsics(model.mjmodel(), cam, s.camera_width, s.camera_height);
  }
  if (s.vision_enabled) ibvs_ = std::make_unique<vision::Ibvs>(s.ibvs);
}

void ScenarioController::onFrame(const uint8_t* rgb, const float* depth, double stamp,
                                 const Eigen::Vector3d& cam_pos, const Eigen::Matrix3d& cam_rot,
                                 const RobotModel& model) {
  if (!segmenter_) return;
  segmenter_->detect(rgb, depth, K_, stamp, det_);
  if (det_.valid && det_.hasDepth()) {
    object_world_ = cam_pos + cam_rot * det_.p_optical;
    object_base_ = model.baseRotation().transpose() * (object_world_ - model.basePosition());
  }
  if (servoing_) ibvs_->onDetection(det_, K_, model);
}

void ScenarioController::armTask(double t) {
  arm_ref_ = home_;
  arm_ref_.gripper = s_.gripper_close ? arm::GripperCommand::Close : arm::GripperCommand::Open;
  if (s_.arm_task == "circle") {
    // The end-effector circles the wrist point in the plane normal to its home direction, at constant
    // distance from the wrist (what three wrist joints can do).
    const Eigen::Vector3d d = home_.ee_pos_hf - home_.wrist_pos_hf;
    const Eigen::Vector3d ax = d.normalized();
    const Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(ax).normalized();  // horizontal, left
    const Eigen::Vector3d e2 = ax.cross(e1);                                     // up
    const double r = std::min(s_.circle_radius_m, 0.5 * d.norm());
    const double w = 2.0 * M_PI / s_.circle_period_s;
    const double along = std::sqrt(d.squaredNorm() - r * r);
    arm_ref_.ee_pos_hf = home_.wrist_pos_hf + along * ax + r * (std::cos(w * t) * e1 + std::sin(w * t) * e2);
    arm_ref_.ee_vel_hf = r * w * (-std::sin(w * t) * e1 + std::cos(w * t) * e2);
  }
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
  ActuatorVector tau = loco_->update(model, st, cmd_, dt);
  armTask(t);
  if (ibvs_ && !servoing_ && t >= s_.vision_start_s) {
    ibvs_->reset(st.q.segment<kNumWristJoints>(kArmJoint + kNumShelbowJoints));  // q_wr^d(0) of eq. 10
    servoing_ = true;
    events_.push_back({t, "visual_servo"});  // short: no allocation in the tick
  }
  if (servoing_) {
    arm_ref_.wrist_mode = arm::WristMode::Joint;  // eq. 8 with the references of eq. 10
    ibvs_->update(t, dt, arm_ref_);
    const bool lost = ibvs_->lost(t);  // hold, then report: the behaviour tree reacts to these events
    if (lost != lost_reported_) {
      events_.push_back({t, lost ? "object_lost" : "object_seen"});
      lost_reported_ = lost;
    }
  }
  if (!loco_->supervisor().tripped()) arm_->update(model, st, arm_ref_, dt, tau);
  if (loco_->supervisor().tripped() && !tripped_reported_) {
    tripped_reported_ = true;
    events_.push_back({t, "supervisor_damping: " + std::string(locomotion::toString(loco_->supervisor().reason()))});
  }
  return tau;
}

}  // namespace sag::app
