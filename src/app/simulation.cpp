#include "app/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace sag::app {

namespace {
using Clock = std::chrono::steady_clock;
double usBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
}  // namespace

void setUpWorld(const Scenario& s, sim::World& world) {
  const SimSetup& sim = s.sim;
  const FaultSetup& faults = sim.faults;
  if (faults.model.active()) world.perturbModel(faults.model);  // first: the kicks' force needs the world's mass
  if (faults.floor_friction > 0) world.setFloorFriction(faults.floor_friction);
  for (const auto& k : faults.kicks) world.addKick(k);
  world.setStaticBodyPosition("stool", Eigen::Vector3d(sim.stool_xy.x(), sim.stool_xy.y(), 0.0));
  world.setStaticBodyPosition("stool2", Eigen::Vector3d(sim.stool2_xy.x(), sim.stool2_xy.y(), 0.0));
  world.setFreeBodyPose("bottle", sim.bottle_position, sim.bottle_rot);
  // The distractor exists in models/scene_arena.xml; another scene needs it only when it is enabled.
  if (sim.distractor_enabled || mj_name2id(world.model(), mjOBJ_BODY, "distractor") >= 0) {
    world.setStaticBodyPosition("distractor", sim.distractor_position);
  }
  world.setBasePose(sim.base_position, sim.base_yaw_rad);
  world.setJointPositions(sim.q_init);
  for (const auto& p : sim.pushes) world.addPush(p);
  for (const auto& m : sim.object_moves) world.addObjectMove(m);
  if (!sim.people.empty() || !sim.throws.empty()) world.addPeople(sim.people, sim.throws);
  world.forward();
}

void recordPeople(const sim::People& people, double t, PeopleRecord& pr, Eigen::Vector3d& attach_point) {
  pr.count = std::min(people.numPeople(), PeopleRecord::kMax);
  const bool was_on = pr.push_on;
  pr.push_on = false;
  pr.push_force.setZero();
  for (int i = 0; i < pr.count; ++i) {
    const sim::PersonStatus& ps = people.status(i);
    pr.hand[i] = ps.hand;
    if (ps.spring_on) {
      pr.push_on = true;
      pr.push_force = ps.spring_force;
      pr.push_point = ps.spring_point;
    }
  }
  for (int i = 0; i < pr.count; ++i) pr.body[i] = people.bodyAt(i, t);
  if (pr.push_on && !was_on) attach_point = pr.push_point;
  pr.push_disp_m = pr.push_on ? (pr.push_point - attach_point).norm() : 0.0;
  pr.object_in_flight = false;
  for (int k = 0; k < people.numThrows(); ++k) {
    pr.object_in_flight |= people.throwRecord(k).outcome == sim::ThrowRecord::Outcome::kInFlight;
  }
  pr.object_held = people.holder() >= 0;
}

Simulation::Simulation(const Scenario& s)
    : s_(s),
      world_(s.sim.scene_path, s.robot.robot),
      imu_(s.sim.imu, s.sim.seed + sim::ImuModel::kSeedOffset),
      joints_(s.sim.joint_sensors, s.sim.seed + sim::JointSensors::kSeedOffset),
      sensor_faults_(s.sim.faults.state),
      actuator_faults_(s.sim.faults.actuator) {
  setUpWorld(s, world_);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  BaseReference& ref = sensors_.base_reference;
  ref.base_pos = ref.base_linvel_world = ref.base_angvel_body = Eigen::Vector3d::Constant(nan);
  ref.base_quat.coeffs().setConstant(nan);
  RobotParams rp = s.robot;
  rp.period_s = world_.timestep();  // the robot ticks once per physics step
  robot_ = std::make_unique<Robot>(rp);
  // The record's kinematics are the truth's: a model of its own (the robot's runs on what its sensors read).
  truth_model_ = std::make_unique<RobotModel>(robot_->model().description());
  bottle_ = mj_name2id(world_.model(), mjOBJ_BODY, "bottle");  // a scene without the target: NaN in the record
}

// The faults that start at a time: the IMU's bias step, one foot on a slippery patch.
void Simulation::applyTimedFaults(double t) {
  const FaultSetup& f = s_.sim.faults;
  if (!imu_stepped_ && f.imu_step_s >= 0 && t + 1e-9 >= f.imu_step_s) {
    imu_.stepBias(f.imu_step_gyro_radps, f.imu_step_accel_mps2);
    imu_stepped_ = true;
  }
  if (!slipping_ && f.slip_leg >= 0 && t + 1e-9 >= f.slip_start_s) {
    world_.setFootFriction(f.slip_leg, f.slip_friction);
    slipping_ = true;
  }
}

// What the robot's sensors read at this tick, with the sensor faults on them.
void Simulation::sense(const sim::Measurements& meas, const sim::CameraFrame* f) {
  const RobotState& st = meas.state;
  sensors_.time_s = st.time_s;
  sensors_.q = joints_.q();
  sensors_.qd = joints_.qd();
  sensors_.imu = imu_.read(meas.imu_acc, meas.imu_gyro, world_.timestep());
  sensors_.tau_measured = joints_.tau();  // what the motors applied at the last step, as the sensors read it
  sensors_.gripper = gripper_.status();   // the status register as of the last tick
  // The base's reference only for estimation.source = truth; otherwise it stays NaN (nothing runs on it unseen).
  if (s_.robot.estimation.source == estimation::EstimationParams::Source::Truth) {
    baseReferenceOf(st, sensors_.base_reference);
  }
  if (sensor_faults_.active()) sensor_faults_.apply(sensors_);
  sensors_.frame = nullptr;
  if (f) {
    frame_in_ = {f->stamp_s, f->image.width, f->image.height, f->image.rgb.data(), f->image.depth_m.data()};
    sensors_.frame = &frame_in_;
  }
}

void Simulation::recordTick(const sim::Measurements& meas) {
  const RobotState& st = meas.state;
  rec_.t_s = st.time_s;
  rec_.dt_s = world_.timestep();
  rec_.state = st;
  rec_.state.gripper = gripper_.status();  // the gripper's own controller's truth
  rec_.foot_force = meas.foot_force;
  rec_.pad_force_n = meas.pad_force_n;
  rec_.contacts = meas.robot_contacts;
  rec_.applied = world_.appliedCommand();
  truth_model_->update(st);
  deriveFromModel(*truth_model_, rec_);
  for (int i = 0; i < 3; ++i) rec_.object_truth_world[i] = bottle_ >= 0 ? world_.data()->xpos[3 * bottle_ + i] : NAN;
  if (const sim::People* people = world_.people()) recordPeople(*people, st.time_s, rec_.people, push_attach_);
  robot_->report(rec_.robot);
}

StepStatus Simulation::step() {
  meas_ = world_.measure();
  const RobotState& st = meas_.state;
  const double t = st.time_s;
  applyTimedFaults(t);
  joints_.read(st.q, st.qd, world_.appliedCommand(), world_.timestep());  // the encoders and torque sensors
  const sim::CameraFrame* f = frames_ ? frames_->deliver(t) : nullptr;
  frame_delivered_ = f != nullptr;
  if (f && keep_frames_) {
    last_frame_.width = f->image.width;
    last_frame_.height = f->image.height;
    last_frame_.rgb.assign(f->image.rgb.begin(), f->image.rgb.end());
    if (keep_depth_) last_frame_.depth_m.assign(f->image.depth_m.begin(), f->image.depth_m.end());
    last_stamp_s_ = f->stamp_s;
  }
  sense(meas_, f);
  const auto c0 = Clock::now();
  const RobotCommand& cmd = robot_->tick(sensors_);
  control_us_ = usBetween(c0, Clock::now());
  command_ = cmd.tau;
  command_[kGripperActuator] = gripper_.update(cmd.gripper, st.q[kGripperJoint], st.qd[kGripperJoint], world_.timestep());
  saturated_ += world_.setCommand(actuator_faults_.active() ? actuator_faults_.apply(t, command_) : command_);
  recordTick(meas_);

  fall_reason_ = s_.sim.fallReason(st.base_pos, rec_.tilt_deg);
  if (fall_reason_) return StepStatus::Fell;
  // The camera renders only at its own rate (the frame reaches the robot after the latency).
  if (frames_ && frames_->due(t)) frames_->capture(world_.data(), t);
  const auto p0 = Clock::now();
  world_.step();
  physics_us_ = usBetween(p0, Clock::now());
  if (world_.stateWasReset()) return StepStatus::MujocoReset;
  if (rec_.robot.finished) return StepStatus::BehaviourDone;
  return StepStatus::Running;
}

}  // namespace sag::app
