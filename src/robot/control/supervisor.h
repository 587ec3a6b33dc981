// Supervisor: the robot-level safety layer of the whole-body controller (legs, arm and gripper), in the 1 kHz tick.
//  Trips (for good: the gait stops, every joint goes to a damping mode tau = -D qd, and the reason is kept):
//    a fall (trunk roll/pitch beyond a bound, trunk too low), a non-finite state estimate, a non-finite command
//    (as libfranka rejects non-finite commands). A trip takes effect in the tick that sees it.
//  Monitors (each counted: ticks in violation, episodes, first time, worst value; each may fail the run, `fail`):
//    joint_position  q beyond the model's joint range by more than a margin;
//    joint_velocity  |qd| beyond the model's `user` velocity limit (facts 1.6, 2.6), enforced: the command of such
//                    a joint is replaced by a brake torque against the excess speed;
//    torque_rate     |d tau / dt| of the command that leaves beyond a limit (libfranka's 1000 N m/s per arm joint);
//                    by default enforced, as libfranka's limitRate does (the IBVS's references step at 30 Hz): the
//                    ticks it limits are counted as `acted`; with enforcement off, a violation;
//    foot_force      a foot's contact force beyond a limit (the leg's load cell);
//    arm_following   a joint-space arm reference (the wrist's q^d of eq. 8, or all seven joints) more than 5 deg
//                    from the joints (Kinova's following-error bound): the arm then holds the last reference that
//                    was within the bound, at rest (the IBVS paused there), for at least min_hold_s and until the
//                    joints are back within half the bound of it;
//    qp_infeasible, qp_iterations  ticks where the trunk QP was infeasible or hit its iteration cap.
// Allocation-free; the joint limits are read from the controller's model at construction.
#pragma once

#include <array>
#include <string_view>

#include "robot/arm/arm_types.h"
#include "robot/locomotion/qp_solver.h"
#include "robot/model/robot_model.h"

namespace sag::control {

enum class Monitor : int {
  JointPosition,
  JointVelocity,
  TorqueRate,
  FootForce,
  ArmFollowing,
  QpInfeasible,
  QpIterations,
};
inline constexpr int kNumMonitors = 7;
std::string_view toString(Monitor m);  // the summary's and the config's name: "joint_position", ...
std::string_view unitOf(Monitor m);    // of the limit and the worst value

struct MonitorParams {
  bool enabled = true;
  bool fail = false;   // a violation fails the run (the summary's checks)
  double limit = 0;    // see SupervisorParams' defaults for each monitor's meaning and unit
};

struct SupervisorParams {
  double max_tilt_rad = 0.7;        // |roll| or |pitch| beyond this is a fall [rad]
  double min_height_m = 0.25;       // trunk origin above the ground [m]
  double leg_damping = 30.0;        // damping mode [N m s/rad]
  double arm_damping = 3.0;
  std::array<MonitorParams, kNumMonitors> monitors = {{
      {true, false, 0.02},     // joint_position: margin beyond the range [rad] (MuJoCo's limits are soft)
      {true, false, 0.0},      // joint_velocity: margin beyond the user limit [rad/s]
      {true, false, 1000.0},   // torque_rate: arm joints [N m/s] (libfranka kMaxTorqueRate)
      {true, false, 4000.0},   // foot_force: [N]
      {true, false, 0.0872665},// arm_following: 5 deg [rad]
      {true, false, 0.0},      // qp_infeasible (no limit)
      {true, false, 0.0},      // qp_iterations (no limit)
  }};
  double leg_torque_rate_limit = 0;     // legs [N m/s]; 0: not monitored (hydraulic, high bandwidth)
  bool enforce_torque_rate = true;      // rate-limit the command, as libfranka does by default (else only counted)
  double velocity_brake_gain = 5.0;     // brake torque per rad/s above the velocity limit [N m s/rad]
  double min_hold_s = 0.2;              // arm_following: the shortest hold [s]
};

enum class SafetyReason { None, Tilt, Height, NonFiniteState, NonFiniteCommand };
std::string_view toString(SafetyReason r);

struct MonitorStats {
  long ticks = 0;       // ticks in violation
  long episodes = 0;    // violations that started (a run of consecutive ticks is one)
  double first_s = -1;  // time of the first violation [s]
  double worst = 0;     // largest value seen beyond the limit (e.g. the largest |qd| - limit) [the limit's unit]
  int worst_index = -1; // the joint or leg of the worst value
  bool active = false;  // violated at the last tick
  long acted = 0;       // ticks the supervisor changed the command for it (brake, rate limit, arm hold)
};

class Supervisor {
 public:
  Supervisor(const SupervisorParams& p, const RobotModel& model);
  // (state, model updated with it, ground height) => trips on a fall or a non-finite state; the joint position,
  // joint velocity and foot-force monitors. Returns true when the robot is (now or already) in damping mode.
  bool check(const RobotState& s, const RobotModel& model, double ground_z);
  // (the whole command, the state) => trips on a non-finite command; enforces the velocity limits (brake) and
  // the torque rate (when enforced), counts the torque-rate monitor; tau is modified in place. Returns tripped().
  bool checkCommand(ActuatorVector& tau, const RobotState& s, double dt);
  // (the arm reference about to be followed, the state) => the same reference, or, while the arm-following
  // monitor holds the arm, the last wrist reference within the bound at rest. Call before the arm controller.
  const arm::ArmReference& guardArm(const arm::ArmReference& ref, const RobotState& s);
  bool holdingArm() const { return holding_; }
  void observeQp(locomotion::QpStatus status, double t);
  void damping(const RobotState& s, ActuatorVector& tau) const;

  bool tripped() const { return reason_ != SafetyReason::None; }
  SafetyReason reason() const { return reason_; }
  double tripTime() const { return trip_time_; }
  const MonitorStats& stats(Monitor m) const { return stats_[static_cast<int>(m)]; }
  const MonitorParams& params(Monitor m) const { return p_.monitors[static_cast<int>(m)]; }
  // A monitor configured to fail the run saw a violation.
  bool failed() const;
  // The monitor whose violation started at this tick, for the event log (-1: none); cleared by the call.
  int takeNewViolation();
  const SupervisorParams& params() const { return p_; }

 private:
  void count(Monitor m, bool violated, double value, int index, double t);
  SupervisorParams p_;
  std::array<MonitorStats, kNumMonitors> stats_{};
  SafetyReason reason_ = SafetyReason::None;
  double trip_time_ = -1;
  // Joint limits from the model (kJointNames order): range where limited, velocity limit where given (0: none).
  JointVector q_lo_ = JointVector::Zero(), q_hi_ = JointVector::Zero(), qd_max_ = JointVector::Zero();
  std::array<bool, kNumJoints> limited_{};
  std::array<double, kNumActuators> tau_limit_{};
  ActuatorVector tau_prev_ = ActuatorVector::Zero();
  bool have_prev_ = false;
  arm::ArmReference held_;   // the last arm reference within the following bound
  bool have_held_ = false, holding_ = false;
  double hold_start_s_ = 0;
  unsigned new_violations_ = 0;  // bit per monitor
};

}  // namespace sag::control
