// SagContext: what the SAG behaviour-tree nodes (sag_nodes.h) share. Refreshed by TreeBehaviour every tick:
// the model, state and perception of the tick (read), the References the nodes write, the phase they are in,
// and the run's SAG statistics (time to detect and to grasp, losses, attempts, turns).
#pragma once

#include <cmath>
#include <limits>

#include "robot/behavior/references.h"
#include "robot/behavior/sag_motion.h"
#include "common/events.h"
#include "robot/model/robot_model.h"
#include "robot/vision/perception.h"

namespace sag::navigation {
class Navigator;
}

namespace sag::behavior {

// Tuning of the SAG phases (config/defaults.yaml, `sag.*`); what varies per node is a port in the tree XML.
struct SagParams {
  SearchParams search;
  GraspParams grasp;
  double confirm_frames = 3;        // a detection is confirmed after this many frames in a row
  int attempts = 8;                 // Search-Approach-Grasp attempts (a loss or a missed grasp uses one)
  double lost_after_s = 1.0;        // not seen for this long: lost (Approach/Grasp react) [s]
  double arm_move_s = 2.5;          // duration of a point-to-point arm motion (min-jerk) [s]
  double place_move_s = 4.0;        // Grasp: the arm from the servo's pose to the carry pose while the base walks
                                    // (the wrist turns the tool down: J7 peaked at 99% of its speed limit in 2.5 s)
  double turn_rate_radps = 0.5;     // base yaw rate while turning [rad/s]
  double heading_gain = 1.5;        // yaw rate per rad of heading error [1/s]
  double aligned_rad = 0.12;        // the base is aligned with the object below this heading error [rad]
  double approach_speed_mps = 0.3;  // forward speed in Approach [m/s]
  double back_off_speed_mps = 0.1;  // Approach walk begun nearer than stop_depth_m: backward speed bound [m/s]
  double wrist_speed_mps = 0.04;    // the Shelbow reference's speed while the wrist servoes [m/s]
  double approach_gain = 0.6;       // forward speed per metre of remaining depth [1/s]
  double stop_depth_m = 0.7;        // Approach ends at this camera depth [m]
  // The walk round obstacles (FollowPath, beyond the paper):
  double path_lookahead_m = 0.6;    // the base heads for the path's point this far on [m]
  double path_max_vy_mps = 0.2;     // lateral speed bound [m/s]
  double path_view_offset_rad = 0.8;  // the heading at most this far from the walk's direction [rad]
  double walk_stop_m = 1.5;         // Grasp: the servoed walk ends with the object this far ahead [m]
  double grasp_distance_m = 0.90;   // Grasp: the base places the object this far ahead of the trunk [m]
  double grasp_speed_mps = 0.15;    // Grasp: walking speed bound [m/s]
  double wrist_pull_back_m = 0.15;  // Grasp: the wrist's longitudinal distance reduced by this [m]
  double wrist_above_object_m = 0.15;  // Grasp: the wrist this far above the object's height (paper: 0) [m]
  double estimate_s = 1.0;          // Grasp: the object's position averaged over this [s]
  double place_timeout_s = 20.0;    // Grasp: the base placement fails after this [s]
  double settle_s = 1.5;            // after the trot stops, before the open-loop grasp [s]
  double lean_s = 1.0;              // for the pitch of eq. 11 [s]
  double descend_s = 1.5;           // pre-grasp to grasp [s]
  double close_s = 1.0;             // gripper closing time [s]
};

struct SagStats {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double time_to_detect_s = kNone;  // first confirmed detection
  double time_to_grasp_s = kNone;   // first time the gripper's status said gripped (objectGripped())
  double grasp_opening_m = kNone;   // the gripper's opening then [m]
  int object_losses = 0;
  int grasp_attempts = 0;
  int lying_grasps = 0;  // of them, of an object lying on its side, across its axis (sag.grasp.lying)
  int search_turns = 0;
  // Beyond the paper (issue 27): walks round obstacles (FollowPath) and their planned length, walks to a vantage
  // (WalkToVantage), waits for an object behind an obstacle (ObjectInSight's occluded_s).
  int path_walks = 0;
  double path_planned_m = 0;
  int vantage_walks = 0;
  int occlusion_waits = 0;
  char failure[Event::kTextSize] = "";  // why the tree failed, if it did
};

struct SagContext {
  SagParams p;
  // The tick (read-only for nodes).
  const RobotModel* model = nullptr;
  const RobotState* state = nullptr;
  const vision::PerceptionOut* perception = nullptr;
  double t = 0;
  // What the nodes command.
  References refs;
  const char* phase = "Idle";  // Search, Approach, Grasp (static strings)
  SearchSide side = SearchSide::Left;  // the side the search is on (where A or B is)
  double wrist_phi = 0;        // where the wrist is on the search circle [rad]
  arm::ArmReference home;      // the initial arm reference (the default posture after a lift)
  SagStats stats;
  EventQueue* events = nullptr;
  navigation::Navigator* nav = nullptr;  // the robot's obstacle map and path (nullptr: the paper's straight walk)

  // The object's last sighting in the horizontal frame of now (NaN if never seen).
  Eigen::Vector3d objectHf() const { return model->toHorizontal(perception->object_world); }
  // The gripper stopped on something while closing (its status register's gOBJ 2; ObjectInGripper).
  bool objectGripped() const {
    return state->gripper.motion == GripperStatus::Motion::StoppedOnObjectClosing &&
           std::fabs(state->gripper.opening_m - p.grasp.object_width_m) <= p.grasp.width_tol_m;
  }
  bool objectSeenWithin(double s) const { return perception->everSeen() && t - perception->last_seen_s <= s; }
  // The arm's measured pose now, HF (where a motion starts from).
  ArmPose measuredArmPose() const {
    ArmPose a;
    a.wrist_hf = model->toHorizontal(model->wristPosition());
    a.ee_hf = model->toHorizontal(model->eePosition());
    a.ee_rot_hf = model->horizontalRotation().transpose() * model->eeRotation();
    return a;
  }
};

}  // namespace sag::behavior
