// What the robot's computer infers from its own sensors: its feet's contacts (contact_estimator.h) and its
// base's pose and twist (base_estimator.h), and where the base state comes from.
#pragma once

#include "robot/estimation/base_estimator.h"
#include "robot/estimation/contact_estimator.h"
#include "robot/estimation/start_alignment.h"

namespace sag::estimation {

struct EstimationParams {
  // ekf: the base from the robot's own EKF; truth: from RobotSensors::base_reference (the simulator's, for
  // comparison; the EKF then runs in its shadow).
  enum class Source { Ekf, Truth } source = Source::Ekf;
  ContactParams contact;
  BaseEstimatorParams base;
  StartPose start;  // where the robot stands at the start (a scenario: robot.base_position, robot.base_yaw_deg)
};

inline const char* toString(EstimationParams::Source s) { return s == EstimationParams::Source::Ekf ? "ekf" : "truth"; }

}  // namespace sag::estimation
