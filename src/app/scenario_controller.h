// The controller a scenario runs (posture or locomotion) and the script of base commands it follows:
// gait start/stop times, velocity commands from command.start_s, and the turn task (a heading change).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "app/scenario.h"
#include "arm/arm_controller.h"
#include "locomotion/locomotion_controller.h"
#include "locomotion/posture_controller.h"
#include "model/robot_model.h"

namespace sag::app {

struct ControllerEvent {
  double t_s;
  std::string what;
};

class ScenarioController {
 public:
  ScenarioController(const Scenario& s, RobotModel& model);
  ActuatorVector tick(const RobotModel& model, const RobotState& st, double dt);
  // Events since the last call (gait start/stop, supervisor trip); drained by the runner.
  std::vector<ControllerEvent>& events() { return events_; }
  const locomotion::LocomotionController* locomotion() const { return loco_.get(); }
  const arm::ArmController* arm() const { return arm_.get(); }
  // The vision pipeline (the robot's vision computer): segmentation of a delivered frame, the object's
  // 3-D position with the camera pose of the capture time, and, when visual servoing is on, the IBVS update.
  void onFrame(const uint8_t* rgb, const float* depth, double stamp, const Eigen::Vector3d& cam_pos,
               const Eigen::Matrix3d& cam_rot, const RobotModel& model);
  bool hasVision() const { return segmenter_ != nullptr; }
  bool visualServoing() const { return servoing_; }
  const vision::Detection& detection() const { return det_; }
  const Eigen::Vector3d& objectWorld() const { return object_world_; }  // NaN until seen
  const Eigen::Vector3d& objectBase() const { return object_base_; }    // trunk frame, NaN until seen
  const vision::Ibvs* ibvs() const { return ibvs_.get(); }
  const arm::ArmReference& armReference() const { return arm_ref_; }
  const locomotion::BaseCommand& command() const { return cmd_; }

 private:
  const Scenario& s_;
  std::unique_ptr<locomotion::PostureController> posture_;
  std::unique_ptr<locomotion::LocomotionController> loco_;
  std::unique_ptr<arm::ArmController> arm_;
  std::unique_ptr<vision::ColorSegmenter> segmenter_;
  std::unique_ptr<vision::Ibvs> ibvs_;
  vision::CameraIntrinsics K_;
  vision::Detection det_;
  Eigen::Vector3d object_world_ = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d object_base_ = Eigen::Vector3d::Constant(std::nan(""));
  bool servoing_ = false, lost_reported_ = true;
  arm::ArmReference home_, arm_ref_;
  void armTask(double t);
  locomotion::BaseCommand cmd_;
  double yaw_start_ = 0, yaw_unwrapped_ = 0, yaw_prev_ = 0;
  bool started_ = false, stopped_ = false, tripped_reported_ = false, yaw_init_ = false;
  std::vector<ControllerEvent> events_;
};

}  // namespace sag::app
