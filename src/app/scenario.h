// A scenario: the typed, validated form of a scenario YAML (config/defaults.yaml lists every key).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "arm/arm_controller.h"
#include "common/config.h"
#include "locomotion/locomotion_controller.h"
#include "locomotion/posture_controller.h"
#include "sim/camera_sensor.h"
#include "sim/world.h"
#include "vision/ibvs.h"
#include "vision/segmentation.h"

namespace sag::app {

struct Scenario {
  std::string name;
  std::string file;  // the YAML it came from
  Config config;     // the exact configuration (with --set overrides)

  std::string description;
  std::string scene_path;
  double duration_s = 5;
  unsigned seed = 0;
  std::string controller;

  Eigen::Vector3d base_position;
  double base_yaw_rad = 0;
  JointVector q_init = JointVector::Zero();
  Eigen::Vector2d stool_xy;
  Eigen::Vector3d bottle_position;
  locomotion::PostureParams posture;
  locomotion::LocomotionParams locomotion;  // nominal_feet_hf is filled from the model at run time
  double gait_start_s = -1, gait_stop_s = -1;

  // Arm controller and its task.
  arm::ArmParams arm;
  arm::WristMode wrist_mode = arm::WristMode::Joint;
  bool gripper_close = false;
  std::string arm_task = "hold";  // hold | circle
  double circle_radius_m = 0.05, circle_period_s = 4.0;
  Eigen::Vector3d wrist_offset_hf = Eigen::Vector3d::Zero();

  // Base command script.
  double command_start_s = 1.5;
  locomotion::BaseCommand command;
  double yaw_delta_rad = 0;

  // Vision: colour segmentation + IBVS on the wrist.
  bool vision_enabled = false;
  double vision_start_s = 0.5, vision_metrics_start_s = 0.5;
  vision::IbvsParams ibvs;
  vision::SegmentationParams segmentation;
  sim::CameraSensorParams camera_sensor;

  bool camera_enabled = true;
  int camera_width = 640, camera_height = 480;
  double camera_rate_hz = 30;

  bool video_enabled = true;
  double video_fps = 30;
  int video_width = 960, video_height = 540;
  double view_distance_m = 3.2, view_azimuth_deg = 135, view_elevation_deg = -20;
  double log_rate_hz = 100;

  std::vector<std::string> checks;
  double max_base_height_error_m = 0.02, max_tilt_deg = 5, settle_s = 0.5;
  double max_drift_m = 0.3, speed_tolerance_rel = 0.15, heading_tolerance_deg = 15;
  double stiffness_tolerance_rel = 0.15, max_wrist_error_mm = 20;
  double max_time_to_center_s = 1.5, max_feature_err = 0.15;
  double fall_min_height_m = 0.25, fall_max_tilt_deg = 60;
  std::vector<sim::Push> pushes;
};

// Names of the scenarios shipped in config/scenarios/.
std::vector<std::string> scenarioNames();
// SCENARIO is a name from config/scenarios/ or a path to a YAML file. Throws InputError.
std::string resolveScenario(const std::string& name_or_path);
// Loads, applies the --set overrides, validates. Throws InputError naming file, key and expectation.
Scenario loadScenario(const std::string& name_or_path, const std::vector<std::string>& sets);

}  // namespace sag::app
