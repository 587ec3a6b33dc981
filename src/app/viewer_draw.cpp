// The viewer's drawing: the eye-in-hand camera in the window's context, the scene with its decorations (through
// the video's marker drawer), the camera inset with the robot's detection, the overlay and the state file.
#include "app/viewer_window.h"

namespace sag::app::viewer_detail {

namespace {

// The viewer's decorations go through the video's marker drawer (sim::ViewMarkers, sim::addMarkers).
void addArrow(sim::ViewMarkers& mk, const Eigen::Vector3d& from, const Eigen::Vector3d& to, const float rgba[4],
              double width_m) {
  mk.addArrow(from.data(), to.data(), rgba, width_m);
}
void addSphere(sim::ViewMarkers& mk, const Eigen::Vector3d& p, double radius_m, const float rgba[4]) {
  mk.addSphere(p.data(), radius_m, rgba);
}
void addSegment(sim::ViewMarkers& mk, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const float rgba[4],
                double radius_m) {
  mk.addSegment(a.data(), b.data(), rgba, radius_m);
}

}  // namespace

void Viewer::renderCamera(sim::RgbdFrame& out) {
  Session& ss = *ss_;
  const mjModel* m = ss.world().model();
  const int w = s_.sim.camera_width, h = s_.sim.camera_height;
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  cam_scene_->update(ss.world().data(), cam_id_);
  const mjrRect vp{0, 0, w, h};
  mjr_render(vp, &cam_scene_->mjv(), &con_);
  mjr_readPixels(cam_rgb_bottom_up_.data(), cam_depth_raw_.data(), vp, &con_);
  mjr_setBuffer(mjFB_WINDOW, &con_);
  const size_t n = static_cast<size_t>(w) * h;
  if (out.width != w || out.height != h) {
    out.width = w;
    out.height = h;
    out.rgb.resize(3 * n);
    out.depth_m.resize(n);
  }
  sim::flipRows(cam_rgb_bottom_up_.data(), w, h, out.rgb.data());
  sim::depthFromBuffer(m, cam_depth_raw_.data(), w, h, out.depth_m.data());
}

void Viewer::addDecorations() {
  const Session& ss = *ss_;
  const RobotModel& model = ss.sim.robot().model();  // the robot's own estimate of where it is
  const TickRecord& rec = ss.rec();
  auto world_of = [&](const Eigen::Vector3d& p_hf) -> Eigen::Vector3d {
    return model.basePosition() + model.horizontalRotation() * p_hf;
  };
  if (c_.ground_forces) {  // the trunk QP's forces ON the robot, at the feet: 1 m per 2 kN
    static const float kGrf[4] = {0.1f, 0.8f, 0.2f, 1};
    const RobotReport& rep = ss.sim.report();
    if (rep.wbc.has_qp) {
      for (int l = 0; l < kNumLegs; ++l) {
        const Eigen::Vector3d p = model.footPosition(l);
        addArrow(markers_, p, p + 5e-4 * rep.grf[l], kGrf, 0.015);
      }
    }
  }
  if (c_.search_circle) {  // the wrist's Search circle (sag.search.*), its front arc, and the limits A and B
    static const float kArc[4] = {0.2f, 0.6f, 1.0f, 0.9f}, kLim[4] = {1.0f, 0.4f, 0.1f, 1};
    const behavior::SearchParams& sp = s_.robot.behaviour.tree.sag.search;
    const int n = 48;
    const double a = -sp.limit_b_rad, b = sp.limit_a_rad;
    Eigen::Vector3d prev = world_of(behavior::searchWristPoint(sp, a));
    for (int i = 1; i <= n; ++i) {
      const Eigen::Vector3d p = world_of(behavior::searchWristPoint(sp, a + (b - a) * i / n));
      addSegment(markers_, prev, p, kArc, 0.006);
      prev = p;
    }
    addSphere(markers_, world_of(behavior::searchLimitA(sp)), 0.025, kLim);
    addSphere(markers_, world_of(behavior::searchLimitB(sp)), 0.025, kLim);
  }
  if (c_.arm_references) {  // what the arm follows: the Shelbow's wrist point (eq. 6), the TCP (eq. 7)
    static const float kWrist[4] = {1.0f, 0.9f, 0.1f, 1}, kTcp[4] = {1.0f, 0.2f, 0.9f, 1};
    addSphere(markers_, world_of(rec.robot.wbc.arm_ref.wrist_pos_hf), 0.03, kWrist);
    if (rec.robot.wbc.arm_ref.wrist_mode == arm::WristMode::Cartesian) {
      addSphere(markers_, world_of(rec.robot.wbc.arm_ref.ee_pos_hf), 0.02, kTcp);
    }
  }
  const Eigen::Vector3d f = ss.world().perturbationForce();
  if (pert_.active && pert_.select > 0 && f.norm() > 1e-3) {  // the push, at the body's COM: 1 m per 1 kN
    static const float kPush[4] = {1.0f, 0.15f, 0.1f, 1};
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(ss.world().data()->xipos + 3 * pert_.select);
    addArrow(markers_, p - 1e-3 * f, p, kPush, 0.02);
  }
}

void Viewer::drawInset(const mjrRect& vp) {
  const sim::RgbdFrame& cam = ss_->frames.image;
  if (cam.rgb.empty()) return;
  // As the runner's video inset: the camera image with the detection the robot made.
  inset_top_down_ = cam.rgb;
  const vision::PerceptionOut& p = ss_->rec().robot.perception;
  if (p.everSeen() && p.det.valid) vision::drawDetection(inset_top_down_.data(), cam.width, cam.height, p.det);
  const int ih = std::min(cam.height, vp.height / 3), iw = ih * cam.width / cam.height;
  if (iw <= 0 || ih <= 0) return;
  const cv::Mat src(cam.height, cam.width, CV_8UC3, inset_top_down_.data());
  cv::resize(src, inset_scaled_, cv::Size(iw, ih), 0, 0, cv::INTER_AREA);
  inset_bottom_up_.resize(3 * static_cast<size_t>(iw) * ih);
  sim::flipRows(inset_scaled_.data, iw, ih, inset_bottom_up_.data());
  const mjrRect frame{vp.width - iw - 10, vp.height - ih - 10, iw + 4, ih + 4};
  mjr_rectangle(frame, 1, 1, 1, 1);
  const mjrRect rect{vp.width - iw - 8, vp.height - ih - 8, iw, ih};
  mjr_drawPixels(inset_bottom_up_.data(), nullptr, rect, &con_);
}

void Viewer::drawOverlay(const mjrRect& vp) {
  const Session& ss = *ss_;
  const TickRecord& rec = ss.rec();
  const RobotReport& rep = ss.sim.report();
  const bool teleop = c_.teleop.active;
  const locomotion::BaseCommand& cmd = rec.robot.references.base;
  char keys[512], vals[1024];
  std::snprintf(keys, sizeof(keys),
                "Time\nReal-time factor\nSlow motion\nPhase\nBase command\nTrot\nSupervisor\nBase\nPush\n%s%s",
                ss.last_event.empty() ? "" : "Last event\n", ss.stopped ? "STOPPED\n" : "");
  const Eigen::Vector3d f = ss.world().perturbationForce();
  char push[96] = "none (select: double-click, then Ctrl + right drag)";
  if (f.norm() > 0) std::snprintf(push, sizeof(push), "%.0f N on %s", f.norm(), mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select));
  else if (pert_.select > 0) std::snprintf(push, sizeof(push), "%s selected (Ctrl + right drag)", mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select));
  std::snprintf(vals, sizeof(vals),
                "%.2f s%s\n%.2fx%s\nx%.3g\n%s%s\nvx %+.2f  vy %+.2f m/s  yaw %+.2f rad/s  h %.2f m  pitch %+.2f rad\n"
                "%s\n%s%s\nx %.2f  y %.2f  z %.2f m\n%s\n%s%s%s",
                rec.t_s, c_.paused ? "  (paused)" : "", rtf_, rtf_ < 0.9 * c_.speed && !c_.paused ? "  (cannot keep up)" : "",
                c_.speed, rec.robot.phase[0] ? rec.robot.phase : "-", teleop ? "  (G: start the behaviour)" : "", cmd.vx, cmd.vy,
                cmd.yaw_rate, cmd.height, cmd.pitch, rec.robot.wbc.trotting ? "on" : (rec.robot.references.trot ? "starting" : "off"),
                rep.damping ? "DAMPING: " : "ok", rep.damping ? std::string(control::toString(rep.trip_reason)).c_str() : "",
                rec.state.base_pos.x(), rec.state.base_pos.y(), rec.state.base_pos.z(), push,
                ss.last_event.c_str(), ss.last_event.empty() ? "" : "\n", ss.stopped ? (ss.stop_reason + " (Backspace: reset)").c_str() : "");
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, keys, vals, &con_);
  if (c_.help) {
    std::string hk, hw;
    helpText(hk, hw);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMRIGHT, vp, hk.c_str(), hw.c_str(), &con_);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, kMouseKeys, kMouseWhat, &con_);
  } else {
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, "H or F1", "help", &con_);
  }
}

void Viewer::render() {
  const Session& ss = *ss_;
  int w = 0, h = 0;
  glfwGetFramebufferSize(win_, &w, &h);
  const mjrRect vp{0, 0, w, h};
  mjr_setBuffer(mjFB_WINDOW, &con_);
  opt_.flags[mjVIS_CONTACTFORCE] = c_.contact_forces;
  opt_.flags[mjVIS_PERTFORCE] = 1;
  mjv_updateScene(ss.world().model(), const_cast<mjData*>(ss.world().data()), &opt_, &pert_, &cam_, mjCAT_ALL, &scn_);
  markers_.clear();
  addDecorations();
  sim::addMarkers(scn_, markers_);
  mjr_render(vp, &scn_, &con_);
  if (c_.inset && s_.sim.camera_enabled) drawInset(vp);
  drawOverlay(vp);
  glfwSwapBuffers(win_);
  ++frames_drawn_;
}

void Viewer::writeState(double wall_s) {
  const Session& ss = *ss_;
  const TickRecord& rec = ss.rec();
  const RobotReport& rep = ss.sim.report();
  const locomotion::BaseCommand& cmd = rec.robot.references.base;
  const Eigen::Vector3d f = ss.world().perturbationForce();
  const Eigen::Vector3d& p = rec.state.base_pos;
  nlohmann::ordered_json j;
  j["t_s"] = rec.t_s;
  j["wall_s"] = wall_s;
  j["real_time_factor"] = rtf_;
  j["speed"] = c_.speed;
  j["paused"] = c_.paused;
  j["phase"] = rec.robot.phase;
  j["teleop"] = c_.teleop.active;
  j["trot"] = rec.robot.wbc.trotting;
  j["base_pos"] = {p.x(), p.y(), p.z()};
  j["base_cmd"] = {{"vx", cmd.vx}, {"vy", cmd.vy}, {"yaw_rate", cmd.yaw_rate}, {"height", cmd.height}, {"pitch", cmd.pitch}};
  j["supervisor"] = rep.damping ? "damping" : "ok";
  j["supervisor_reason"] = std::string(control::toString(rep.trip_reason));
  j["selected_body"] = pert_.select > 0 ? mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select) : "";
  j["push_active"] = pert_.active != 0;
  j["push_force_n"] = {f.x(), f.y(), f.z()};
  j["push_max_n"] = push_max_n_;  // since the last report
  j["push_impulse_ns"] = push_impulse_ns_;
  j["max_tick_step_m"] = ss.max_tick_step_m;
  j["stopped"] = ss.stopped ? ss.stop_reason : "";
  j["resets"] = resets_;
  j["frames_drawn"] = frames_drawn_;
  j["camera_frames"] = ss.frames.sensor.captured();
  j["detection"] = rec.robot.perception.det.valid;
  push_max_n_ = 0;
  // Whole or not at all: a reader never sees half of it.
  const std::string tmp = o_.state_file + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump() << "\n";
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o_.state_file, ec);
}


}  // namespace sag::app::viewer_detail
