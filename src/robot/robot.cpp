#include "robot/robot.h"

#include <cmath>
#include <cstdio>

#include "robot/arm/arm_controller.h"
#include "robot/behavior/script_behaviour.h"
#include "robot/behavior/tree_behaviour.h"
#include "robot/model/robot_layout.h"
#include "robot/vision/self_mask.h"

namespace sag {

namespace {

// The arm's reference at the home posture (what the behaviours start from).
arm::ArmReference homeOf(const RobotParams& p, const RobotModel& model) {
  arm::ArmReference home = arm::homeReference(model, p.q_home);
  home.wrist_pos_hf += p.behaviour.wrist_offset_hf;
  home.ee_pos_hf += p.behaviour.wrist_offset_hf;
  return home;
}

std::unique_ptr<behavior::Behaviour> makeBehaviour(const RobotParams& p, const RobotModel& model, EventQueue& events,
                                                   navigation::Navigator& nav) {
  const arm::ArmReference home = homeOf(p, model);
  if (p.behaviour.kind == BehaviourParams::Kind::Tree) {
    return std::make_unique<behavior::TreeBehaviour>(p.behaviour.tree, home, p.behaviour.script.command, events,
                                                     &nav);
  }
  return std::make_unique<behavior::ScriptBehaviour>(p.behaviour.script, home, events);
}

}  // namespace

// The SAG's arm geometry from the robot's own model, level at the origin (trunk frame = horizontal frame): the
// wrist circle's centre (the arm's mount), the shoulder (on the first joint's axis, at the second's), the wrist point to TCP
// length (one length: the wrist's axes meet at the wrist point), the carry pose's wrist over the trunk's front
// (the retract posture's wrist, 5 cm further out).
void deriveArmGeometry(const RobotParams& p, behavior::SagParams& sag) {
  RobotModel model(p.robot.name.empty() ? defaultRobot() : p.robot);
  RobotState s;
  s.q = p.q_home;
  model.update(s);
  sag.search.arm_base_hf = model.armBasePosition();
  // The shoulder: on the first joint's axis, where the second's comes nearest (the Gen3's are 5 mm apart).
  const Eigen::Vector3d p1 = model.jointAnchor(kArmJoint), a1 = model.jointAxis(kArmJoint);
  const Eigen::Vector3d p2 = model.jointAnchor(kArmJoint + 1);
  sag.search.shoulder_hf = sag.grasp.shoulder_hf = p1 + a1 * a1.dot(p2 - p1);
  sag.search.ee_radius_m = sag.grasp.tcp_length_m = (model.eePosition() - model.wristPosition()).norm();
  const auto retract = model.description().postures.find("retract");
  if (retract != model.description().postures.end()) {
    const auto q = model.description().armSlots(retract->second);
    for (int j = 0; j < kNumArmJoints; ++j) s.q[kArmJoint + j] = q[j];
    model.update(s);
    sag.grasp.carry_wrist_x_m = model.wristPosition().x() + 0.05;
  }
}

Robot::Robot(const RobotParams& p)
    : p_(p),
      model_(std::make_unique<RobotModel>(p.robot.name.empty() ? defaultRobot() : p.robot)),
      estimator_(p.estimation),
      navigator_(p.navigation) {
  const RobotModel& model = *model_;
  deriveArmGeometry(p_, p_.behaviour.tree.sag);
  vision::PerceptionParams& pp = p_.perception;
  pp.width = p_.camera.width;
  pp.height = p_.camera.height;
  pp.timing = p_.wbc.ibvs.frames;
  const int cam_id = model.cameraId();
  pp.K = vision::cameraIntrinsics(model.mjmodel(), cam_id, pp.width, pp.height);
  if (pp.segmentation.occluder_margin_m > 0) {
    pp.self_mask = vision::gripperSelfMask(model.mjmodel(), cam_id, pp.K, p_.camera.min_depth_m);
  }
  perception_ = std::make_unique<vision::Perception>(pp);
  K_ << pp.K.fx, 0, pp.K.cx, 0, pp.K.fy, pp.K.cy, 0, 0, 1;
  behaviour_ = makeBehaviour(p_, model, events_, navigator_);
  p_.wbc.K = pp.K;
  wbc_ = std::make_unique<control::WholeBodyController>(p_.wbc, model, events_);
  teleop_refs_.arm = homeOf(p_, model);
  teleop_refs_.base = p_.behaviour.script.command;
  // One pose per tick over the longest latency, and a few frame periods more.
  poses_.resize(static_cast<size_t>(std::ceil((p_.camera.max_latency_s + 0.1) / p_.period_s)) + 2);
}

Robot::~Robot() = default;

const RobotCommand& Robot::tick(const RobotSensors& s) {
  stateOf(s, state_);
  const double t = state_.time_s;
  // The estimator always runs (with estimation.source=truth in the shadow of the reference, for the report); with
  // ekf the robot runs on it.
  if (p_.estimation.source == estimation::EstimationParams::Source::Truth) baseOf(s.base_reference, state_);
  if (!estimator_.started()) {  // the first tick: the pose the legs stand the robot at
    model_->update(state_);
    estimator_.align(*model_, s.imu, state_);
  }
  estimator_.predict(s.imu, p_.period_s, state_);
  model_->update(state_);
  // The schedule's prior from the gait of the last tick (this tick's gait runs on this tick's contacts).
  const locomotion::LocomotionController* loco = wbc_->locomotion();
  const estimation::ContactPriorParams& cp = p_.estimation.contact.prior;
  contact_prior_ = loco ? estimation::contactPrior(loco->gait(), cp) : estimation::standingPrior(cp);
  estimator_.correct(s, *model_, p_.period_s, contact_prior_, state_);
  keepPose(t);
  perception_->beginTick(t);
  reportFrameTiming(t, s.frame != nullptr);
  if (s.frame) perceive(t, *s.frame);
  if (teleopActive()) {  // a person drives the base; the behaviour waits for the hand-over
    teleop_refs_.base = teleop_->base;
    teleop_refs_.trot = teleop_->trot;
    refs_ = &teleop_refs_;
  } else {
    refs_ = &behaviour_->tick(*model_, state_, perception_->out(), t);
  }
  cmd_.tau = wbc_->update(*model_, state_, *refs_, p_.period_s);
  cmd_.gripper = wbc_->gripperRequest();
  return cmd_;
}

void Robot::keepPose(double t) {
  PoseAt& e = poses_[pose_count_ % poses_.size()];
  e.t = t;
  e.cam_pos = model_->cameraPosition();
  e.cam_rot = model_->cameraRotation();
  e.base_pos = model_->basePosition();
  e.base_rot = model_->baseRotation();
  ++pose_count_;
}

const Robot::PoseAt* Robot::poseAt(double stamp) const {
  // Newest first: a frame is usually one frame period old.
  const double half_tick = 0.5 * p_.period_s;
  const long n = std::min<long>(pose_count_, static_cast<long>(poses_.size()));
  for (long k = 1; k <= n; ++k) {
    const PoseAt& e = poses_[(pose_count_ - k) % poses_.size()];
    if (std::fabs(e.t - stamp) <= half_tick) return &e;
    if (e.t < stamp - half_tick) return nullptr;
  }
  return nullptr;
}

void Robot::perceive(double t, const CameraFrameIn& f) {
  const PoseAt* pose = poseAt(f.stamp_s);
  if (!pose || f.width != p_.camera.width || f.height != p_.camera.height) {  // cannot be placed: not used
    if (frames_unplaced_++ == 0) {
      char detail[Event::kTextSize];
      std::snprintf(detail, sizeof(detail), "%s (stamp %.3f s at %.3f s)",
                    pose ? "frame size is not camera.width x height" : "no pose at the frame's capture time",
                    f.stamp_s, t);
      events_.push(t, "camera_frame_unplaced", detail);
    }
    return;
  }
  const vision::CameraImage img{f.stamp_s, f.rgb, f.depth_m, pose->cam_pos, pose->cam_rot, pose->base_pos,
                                pose->base_rot};
  const vision::PerceptionOut& out = perception_->onFrame(img);
  navigator_.onDepth(f.depth_m, f.width, f.height, K_, pose->cam_pos, pose->cam_rot, pose->base_pos,
                     pose->base_rot);
  reportSelection(t, out);
  wbc_->onPerception(out, *model_, t);
}

void Robot::reportFrameTiming(double t, bool frame) {
  const vision::PerceptionOut& p = perception_->out();
  char detail[Event::kTextSize];
  if (p.frames_missing > 0 && !frame_late_) {  // the gap has just exceeded (1 + slack) frame periods
    frame_late_ = true;
    std::snprintf(detail, sizeof(detail), "no frame for %.0f ms", 1e3 * p.frame_age_s);
    events_.push(t, "camera_frame_late", detail);
  }
  if (frame && frame_late_) {  // the gap ends with this frame
    frame_late_ = false;
    std::snprintf(detail, sizeof(detail), "%d missing, a %.0f ms gap", p.frames_missing, 1e3 * p.frame_age_s);
    events_.push(t, "camera_frames_missing", detail);
  }
}

void Robot::reportSelection(double t, const vision::PerceptionOut& p) {
  // A frame whose blobs were all rejected, said once until the selection changes.
  if (p.selection != last_selection_ && vision::rejected(p.selection)) {
    char detail[Event::kTextSize];
    std::snprintf(detail, sizeof(detail), "%s: %d candidate%s", vision::toString(p.selection), p.candidates,
                  p.candidates == 1 ? "" : "s");
    events_.push(t, "target_rejected", detail);
  }
  last_selection_ = p.selection;
}

void Robot::report(RobotReport& r) const {
  r.perception = perception_->out();
  if (refs_) r.references = *refs_;
  r.phase = teleopActive() ? "teleop" : behaviour_->phase();
  r.wbc = wbc_->output();
  if (const locomotion::LocomotionController* loco = wbc_->locomotion()) {
    const locomotion::GroundForces& f = loco->telemetry().forces;
    r.grf = f.F;
    r.wrench_des = f.wrench_des;
    r.wrench_qp = f.wrench_out;
  }
  for (int l = 0; l < kNumLegs; ++l) {
    r.foot_contact[l] = estimator_.contacts().contact(l);
    r.foot_force_est[l] = estimator_.contacts().force(l);
  }
  r.contact_prior = contact_prior_;
  r.estimation_source = estimation::toString(p_.estimation.source);
  r.base = estimator_.base().estimate();
  const control::Supervisor& sup = wbc_->supervisor();
  r.damping = sup.tripped();
  r.trip_reason = sup.reason();
  r.trip_s = sup.tripped() ? sup.tripTime() : -1;
  for (int i = 0; i < control::kNumMonitors; ++i) r.monitors[i] = sup.stats(static_cast<control::Monitor>(i));
  r.tree = p_.behaviour.kind == BehaviourParams::Kind::Tree;
  r.finished = behaviour_->finished();
  r.succeeded = behaviour_->succeeded();
  r.failure = behaviour_->failure();
  if (r.tree) r.sag = static_cast<const behavior::TreeBehaviour&>(*behaviour_).stats();
  r.frames_unplaced = frames_unplaced_;
  r.plan_status = navigator_.status();
  r.path = navigator_.path();
  r.plans = navigator_.plans();
}

}  // namespace sag
