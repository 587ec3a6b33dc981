// TickRecord: one tick of a run as a value (state, what each stage produced, the applied command). The
// metrics and the log read this and nothing else: they never reach into the controllers.
#pragma once

#include <array>

#include <Eigen/Dense>

#include "robot/behavior/references.h"
#include "robot/robot.h"
#include "robot/control/whole_body_controller.h"
#include "robot/model/robot_model.h"
#include "robot/vision/perception.h"
#include "sim/robot_contacts.h"

namespace sag::app {

// Evaluation only, from the simulator: the people of the scene (sim/people.h) at one tick.
struct PeopleRecord {
  static constexpr int kMax = 2;
  int count = 0;                                   // people in the scenario
  std::array<Eigen::Vector3d, kMax> body{};        // x, y [m], heading [rad], world
  std::array<Eigen::Vector3d, kMax> hand{};        // hand position, world [m]
  bool push_on = false;                            // a spring-damper links a hand to the robot
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();  // the spring's force ON the robot, world [N]
  Eigen::Vector3d push_point = Eigen::Vector3d::Zero();  // where it acts (the robot's point), world [m]
  double push_disp_m = 0;                          // that point's distance from where the spring attached [m]
  bool object_in_flight = false;                   // the bottle is free after a throw (not yet caught or down)
  bool object_held = false;                        // a person's hand holds the bottle
};

struct TickRecord {
  double t_s = 0, dt_s = 1e-3;  // time of the tick and control period [s]
  RobotState state;
  std::array<Eigen::Vector3d, kNumLegs> foot_force{};  // contact force on each foot, world [N]
  std::array<double, kNumGripperJoints> pad_force_n{};  // normal contact force on each gripper pad [N]
  ActuatorVector applied = ActuatorVector::Zero();     // the command the world applied (after clamping)
  // Derived once from the controller's model.
  Eigen::Matrix3d R_base = Eigen::Matrix3d::Identity();  // world <- trunk
  double tilt_deg = 0;
  Eigen::Vector3d wrist_hf = Eigen::Vector3d::Zero(), ee_hf = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist_vel_hf = Eigen::Vector3d::Zero();  // wrist point velocity relative to the HF
  // What the robot's computer reported at this tick (perception, references, phase, controller output, ...).
  RobotReport robot;
  // Evaluation only, from the simulator (never seen by the controllers): the target object's true position.
  Eigen::Vector3d object_truth_world = Eigen::Vector3d::Zero();
  PeopleRecord people;
  sim::RobotContacts contacts;  // the robot against the room this step (truth, for the metrics)
};

// Fills the model-derived fields (model updated with the state of the tick).
void deriveFromModel(const RobotModel& model, TickRecord& r);

}  // namespace sag::app
