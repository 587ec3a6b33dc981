// Robot: the robot's computer, as one object a real robot or any simulator ticks at 1 kHz. One tick reads top to
// bottom: the state from the sensors => its model => perception (a delivered frame, placed with the robot's own
// camera pose at the capture stamp) => behaviour => whole-body controller (with its supervisor) => the command.
// It links nothing of sim/ or app/ (tests/CMakeLists.txt checks it); docs/architecture.md draws the boundary.
#pragma once

#include <memory>
#include <vector>

#include "common/events.h"
#include "robot/behavior/behaviour.h"
#include "robot/behavior/sag_context.h"
#include "robot/behavior/teleop.h"
#include "robot/control/whole_body_controller.h"
#include "robot/estimation/state_estimator.h"
#include "robot/io.h"
#include "robot/model/robot_model.h"
#include "robot/navigation/navigator.h"
#include "robot/robot_params.h"
#include "robot/vision/perception.h"

namespace sag {

// What the robot's computer did at its last tick, as values (the run's observers read this, never its parts).
struct RobotReport {
  vision::PerceptionOut perception;  // new_frame: a frame was processed at this tick
  behavior::References references;
  const char* phase = "";            // the behaviour's phase or node ("teleop" while a person drives)
  control::WholeBodyOutput wbc;
  // The trunk QP's ground-reaction forces ON the robot, world [N] (zero without the QP).
  std::array<Eigen::Vector3d, kNumLegs> grf{};
  // The trunk controller's base wrench (force, torque), world [N, N m]: the desired W_d (eq. 2) and the one the QP's
  // forces give, A F (eq. 3); they part where the friction cones or the force bounds bind.
  Eigen::Matrix<double, 6, 1> wrench_des = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> wrench_qp = Eigen::Matrix<double, 6, 1>::Zero();
  // The feet as the robot's computer sees them (estimation/contact_estimator.h): contact, and the ground-reaction
  // force estimated from the joint torques, ON the foot, world [N].
  std::array<bool, kNumLegs> foot_contact{};
  std::array<Eigen::Vector3d, kNumLegs> foot_force_est{};
  estimation::ContactPrior contact_prior{};  // the gait's P(contact) the estimate fused (contact_prior.h)
  // Where the base state the robot ran on came from ("ekf" or "truth"), and the EKF's estimate (odometry frame;
  // with truth it runs in the shadow, for comparison).
  const char* estimation_source = "";
  estimation::BaseEstimate base;
  // Supervisor
  bool damping = false;              // tripped: every joint damped, for good
  control::SafetyReason trip_reason = control::SafetyReason::None;
  double trip_s = -1;
  std::array<control::MonitorStats, control::kNumMonitors> monitors{};
  // Behaviour
  bool tree = false;                 // a behaviour tree (sag below is its statistics)
  bool finished = false, succeeded = false;
  const char* failure = "";          // why it failed ("" otherwise)
  behavior::SagStats sag;
  long frames_unplaced = 0;          // frames older than camera.max_latency_s: not processed, so far
  // Navigation: the last plan's status and path (odometry frame), plans so far, the map's obstacle cells.
  navigation::PlanStatus plan_status = navigation::PlanStatus::NoPath;
  navigation::Path path;
  long plans = 0;
};

// The SAG's arm geometry (behavior::SearchParams and GraspParams: the mount, the shoulder, the wrist point to TCP
// length, the carry pose) from the robot's model at p.q_home; their defaults are the paper's robot's. The Robot
// calls it at construction; a scenario calls it first to check its keys against the robot's reach.
void deriveArmGeometry(const RobotParams& p, behavior::SagParams& sag);

class Robot {
 public:
  // Loads its model (p.robot) and behaviour; throws InputError for bad input (e.g. a tree file).
  explicit Robot(const RobotParams& p);
  ~Robot();
  // (sensors at this tick) => (the command for the drives). Allocation-free after the first frames.
  const RobotCommand& tick(const RobotSensors& s);
  void report(RobotReport& r) const;
  RobotReport report() const {
    RobotReport r;
    report(r);
    return r;
  }

  // A person's base commands (the viewer): while t->active, the behaviour is not ticked and the controller
  // follows t's base command and trot, the arm held at home (behavior/teleop.h). nullptr (the default): the
  // behaviour alone. t must outlive its use; it is read at every tick.
  void setTeleop(const behavior::Teleop* t) { teleop_ = t; }
  bool teleopActive() const { return teleop_ && teleop_->active; }

  EventQueue& events() { return events_; }
  // The controller's model at the last tick (its own estimate of where it is) and its parameters.
  const RobotModel& model() const { return *model_; }
  const RobotParams& params() const { return p_; }
  // For diagnostics and benchmarks (the trunk QP's data, the supervisor's limits); observers read report().
  const control::WholeBodyController& wbc() const { return *wbc_; }
  const navigation::Navigator& navigator() const { return navigator_; }

 private:
  // The robot's camera and base poses at each tick of the last camera.max_latency_s (a fixed ring).
  struct PoseAt {
    double t = -1;
    Eigen::Vector3d cam_pos, base_pos;
    Eigen::Matrix3d cam_rot, base_rot;
  };
  void keepPose(double t);
  const PoseAt* poseAt(double stamp) const;
  void perceive(double t, const CameraFrameIn& f);
  // Events of the frame timing (camera_frame_late, camera_frames_missing) and of the target selection
  // (target_rejected: wrong size, outside the gate, ambiguous).
  void reportFrameTiming(double t, bool frame);
  void reportSelection(double t, const vision::PerceptionOut& p);

  RobotParams p_;
  std::unique_ptr<RobotModel> model_;
  estimation::StateEstimator estimator_;
  navigation::Navigator navigator_;  // the obstacle map from the frames' depth, the Approach's path
  Eigen::Matrix3d K_ = Eigen::Matrix3d::Identity();  // the camera's intrinsics, for the map's back-projection
  estimation::ContactPrior contact_prior_ = estimation::evenOdds();  // the gait's, for this tick's contacts
  RobotState state_;
  RobotCommand cmd_;
  EventQueue events_;
  std::vector<PoseAt> poses_;  // ring, sized at construction
  long pose_count_ = 0;
  long frames_unplaced_ = 0;
  bool frame_late_ = false;
  vision::TargetSelection last_selection_ = vision::TargetSelection::None;
  std::unique_ptr<vision::Perception> perception_;
  std::unique_ptr<behavior::Behaviour> behaviour_;
  std::unique_ptr<control::WholeBodyController> wbc_;
  const behavior::References* refs_ = nullptr;
  const behavior::Teleop* teleop_ = nullptr;
  behavior::References teleop_refs_;  // the arm at home, no servo; base and trot from teleop_
};

}  // namespace sag
