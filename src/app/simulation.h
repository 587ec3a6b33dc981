// Simulation: one 1 kHz tick of the simulated robot in its world, the same for `sag run`, `sag view` and the
// tests:
//   the world's sensors (the truth) => state faults => RobotSensors => Robot::tick => actuator faults => motors;
//   the tick's record (TickRecord: the truth, what the robot reported, the people); one fall rule; the camera's
//   capture at its rate; the world's step.
// The caller observes the record after each step (log, metrics, events, video, the viewer's overlay). Both fault
// kinds are skipped when off, so a nominal run is the same bit for bit.
#pragma once

#include <memory>

#include "app/scenario.h"
#include "app/tick_record.h"
#include "robot/robot.h"
#include "sim/camera_sensor.h"
#include "sim/faults.h"
#include "sim/sensor_faults.h"
#include "sim/imu_model.h"
#include "sim/joint_sensors.h"
#include "sim/gripper_driver.h"
#include "sim/frame_source.h"
#include "sim/world.h"

namespace sag::app {

enum class StepStatus { Running, Fell, MujocoReset, BehaviourDone };

// Sets up a scenario's world: the world's faults (model mismatch, floor friction, kicks), the robot's initial
// state, furniture, objects, pushes, object moves, people.
void setUpWorld(const Scenario& s, sim::World& world);

class Simulation {
 public:
  // The world and the robot of the scenario; throws InputError for bad input (a model, a tree file).
  explicit Simulation(const Scenario& s);
  // The camera's frames (nullptr: none; the default). f must outlive its use.
  void setFrameSource(sim::FrameSource* f) { frames_ = f; }
  // Keep a copy of the colour image (and with depth, of the depth) of each delivered frame (the video's inset,
  // run.mcap): lastFrame(), captured at lastFrameStamp().
  void keepFrames(bool on, bool depth = false) { keep_frames_ = on, keep_depth_ = on && depth; }
  const sim::RgbdFrame& lastFrame() const { return last_frame_; }
  double lastFrameStamp() const { return last_stamp_s_; }

  // One tick. Fell: the record shows the fall (fallReason()), the world was not stepped. MujocoReset: MuJoCo
  // found NaN/Inf/huge values and reset the state during the step. BehaviourDone: a behaviour tree ended.
  StepStatus step();
  const TickRecord& record() const { return rec_; }
  const RobotReport& report() const { return rec_.robot; }
  const char* fallReason() const { return fall_reason_; }
  bool frameDelivered() const { return frame_delivered_; }  // at the last step
  double controlUs() const { return control_us_; }          // the robot's tick at the last step [us]
  double physicsUs() const { return physics_us_; }          // the world's step [us]
  long saturated() const { return saturated_; }             // torque entries the world clamped, so far

  const Scenario& scenario() const { return s_; }
  sim::World& world() { return world_; }
  const sim::World& world() const { return world_; }
  Robot& robot() { return *robot_; }
  const Robot& robot() const { return *robot_; }

 private:
  void sense(const sim::Measurements& meas, const sim::CameraFrame* f);
  void recordTick(const sim::Measurements& meas);
  void applyTimedFaults(double t);

  const Scenario& s_;
  sim::World world_;
  std::unique_ptr<Robot> robot_;
  std::unique_ptr<RobotModel> truth_model_;  // the truth's kinematics for the record
  sim::ImuModel imu_;            // the trunk IMU as it reads (noise, bias, walk, saturation)
  sim::JointSensors joints_;     // the encoders (counts, the drive's velocity) and the torque sensors
  bool imu_stepped_ = false, slipping_ = false;  // the IMU bias step and the slippery patch, once applied
  sim::SensorFaults sensor_faults_;
  sim::ActuatorFaults actuator_faults_;
  sim::GripperDriver gripper_;  // the 2F-85's own controller: the request into the motor's force
  ActuatorVector command_ = ActuatorVector::Zero();
  sim::FrameSource* frames_ = nullptr;
  bool keep_frames_ = false, keep_depth_ = false;
  sim::RgbdFrame last_frame_;
  double last_stamp_s_ = 0;
  int bottle_ = -1;
  sim::Measurements meas_;
  RobotSensors sensors_;
  CameraFrameIn frame_in_;
  TickRecord rec_;
  Eigen::Vector3d push_attach_ = Eigen::Vector3d::Zero();
  const char* fall_reason_ = nullptr;
  bool frame_delivered_ = false;
  double control_us_ = 0, physics_us_ = 0;
  long saturated_ = 0;
};

// The people's state of this tick, for the metrics, the log and the video (evaluation data); attach_point keeps
// where the current push spring attached.
void recordPeople(const sim::People& people, double t, PeopleRecord& pr, Eigen::Vector3d& attach_point);

}  // namespace sag::app
