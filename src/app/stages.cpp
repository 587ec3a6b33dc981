#include "app/stages.h"

#include <cstdio>

#include "arm/arm_controller.h"
#include "behavior/script_behaviour.h"
#include "behavior/tree_behaviour.h"
#include "model/robot_layout.h"
#include "vision/self_mask.h"

namespace sag::app {

namespace {

// The arm's reference at the scenario's initial posture (what the behaviours start from).
arm::ArmReference homeOf(const Scenario& s, const RobotModel& model) {
  arm::ArmReference home = arm::homeReference(model, s.sim.q_init);
  home.wrist_pos_hf += s.behaviour.wrist_offset_hf;
  home.ee_pos_hf += s.behaviour.wrist_offset_hf;
  return home;
}

std::unique_ptr<behavior::Behaviour> makeBehaviour(const Scenario& s, const RobotModel& model, EventQueue& events) {
  const arm::ArmReference home = homeOf(s, model);
  if (s.behaviour.kind == BehaviourSetup::Kind::Tree) {
    return std::make_unique<behavior::TreeBehaviour>(s.behaviour.tree, home, s.behaviour.script.command, events);
  }
  return std::make_unique<behavior::ScriptBehaviour>(s.behaviour.script, home, events);
}

}  // namespace

RobotStages::RobotStages(const Scenario& s, const RobotModel& model) {
  vision::PerceptionParams pp;
  pp.segmentation = s.control.segmentation;
  pp.width = s.sim.camera_width;
  pp.height = s.sim.camera_height;
  pp.object_radius_m = s.control.object_radius_m;
  pp.object_height_m = s.control.object_height_m;
  pp.target_feedforward = s.control.target_feedforward;
  pp.bridge_s = s.control.target_bridge_s;
  pp.estimator.meas_noise_m = s.control.target_meas_noise_m;
  pp.select = s.control.select;
  pp.timing = s.control.wbc.ibvs.frames;
  const int cam_id = mj_name2id(model.mjmodel(), mjOBJ_CAMERA, kCameraName);
  pp.K = vision::cameraIntrinsics(model.mjmodel(), cam_id, pp.width, pp.height);
  if (pp.segmentation.occluder_margin_m > 0) {
    pp.self_mask = vision::gripperSelfMask(model.mjmodel(), cam_id, pp.K, s.sim.camera_sensor.min_depth_m);
  }
  perception_ = std::make_unique<vision::Perception>(pp);
  behaviour_ = makeBehaviour(s, model, events_);
  control::WholeBodyParams wp = s.control.wbc;
  wp.K = pp.K;
  wbc_ = std::make_unique<control::WholeBodyController>(wp, model, events_);
  teleop_refs_.arm = homeOf(s, model);
  teleop_refs_.base = s.behaviour.script.command;
}

const ActuatorVector& RobotStages::tick(const RobotModel& model, const RobotState& st, const sim::CameraFrame* f,
                                        double dt) {
  const double t = st.time_s;
  perception_->beginTick(t);
  reportFrameTiming(t, f != nullptr);
  if (f) {
    const vision::CameraImage img{f->stamp_s, f->image.rgb.data(), f->image.depth_m.data(), f->cam_pos,
                                  f->cam_rot,  f->base_pos,         f->base_rot};
    const vision::PerceptionOut& p = perception_->onFrame(img);
    reportSelection(t, p);
    wbc_->onPerception(p, model, t);
  }
  if (teleopActive()) {  // a person drives the base; the behaviour waits for the hand-over
    teleop_refs_.base = teleop_->base;
    teleop_refs_.trot = teleop_->trot;
    refs_ = &teleop_refs_;
  } else {
    refs_ = &behaviour_->tick(model, st, perception_->out(), st.time_s);
  }
  return wbc_->update(model, st, *refs_, dt);
}

void RobotStages::reportFrameTiming(double t, bool frame) {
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

void RobotStages::reportSelection(double t, const vision::PerceptionOut& p) {
  // A frame whose blobs were all rejected, said once until the selection changes.
  if (p.selection != last_selection_ && vision::rejected(p.selection)) {
    char detail[Event::kTextSize];
    std::snprintf(detail, sizeof(detail), "%s: %d candidate%s", vision::toString(p.selection), p.candidates,
                  p.candidates == 1 ? "" : "s");
    events_.push(t, "target_rejected", detail);
  }
  last_selection_ = p.selection;
}

void RobotStages::record(TickRecord& r) const {
  r.perception = perception_->out();
  if (refs_) r.references = *refs_;
  r.phase = teleopActive() ? "teleop" : behaviour_->phase();
  r.wbc = wbc_->output();
}

}  // namespace sag::app
