#include "app/run_video.h"

#include <cstdio>
#include <filesystem>

namespace sag::app {

namespace {
sim::FreeView viewOf(const Scenario& s, const Eigen::Vector3d& target) {
  sim::FreeView v{};
  for (int i = 0; i < 3; ++i) v.lookat[i] = target[i];
  v.distance = s.outputs.view_distance_m;
  v.azimuth_deg = s.outputs.view_azimuth_deg;
  v.elevation_deg = s.outputs.view_elevation_deg;
  return v;
}
}  // namespace

sim::FreeView framedView(const Scenario& s, double fovy_deg, const Eigen::Vector3d& base,
                         const Eigen::Vector3d& object, const PeopleRecord& pr) {
  std::array<Eigen::Vector3d, 2 * PeopleRecord::kMax> extra;
  extra.fill(Eigen::Vector3d::Constant(NAN));  // NaN points are left out of the framing
  for (int i = 0; i < pr.count; ++i) {
    extra[2 * i] = Eigen::Vector3d(pr.body[i].x(), pr.body[i].y(), 1.0);
    extra[2 * i + 1] = pr.hand[i];
  }
  const double aspect = double(s.outputs.video_width) / s.outputs.video_height;
  return frameBoth(base, object, viewOf(s, base), fovy_deg, aspect, extra);
}

RunVideo::RunVideo(const Scenario& s, const mjModel* m, const std::string& path)
    : s_(s), picker_({s.sim.duration_s, 12, 6, 0.5}) {
  const OutputSetup& outs = s.outputs;
  fovy_deg_ = m->vis.global.fovy;  // the external view's (sim::Renderer::viewFovyDeg)
  period_ = 1.0 / outs.video_fps;
  rec_ = std::make_unique<VideoRecorder>(m, outs.video_width, outs.video_height, outs.video_fps, outs.video_thread);
  rec_->reserveTimings(static_cast<size_t>(s.sim.duration_s * outs.video_fps) + 2);
  if (!rec_->open(path, &error_, outs.video_preset)) {
    std::fprintf(stderr, "warning: no video: %s\n", error_.c_str());
    rec_.reset();
  }
}

void RunVideo::onTick(const TickRecord& rec, const mjData* d, const sim::RgbdFrame* inset) {
  const double t = rec.t_s;
  if (rec.robot.phase != last_phase_) {  // snapshots at the phases' starts and at the people's events
    if (rec.robot.phase[0]) picker_.mark(t, rec.robot.phase);
    last_phase_ = rec.robot.phase;
  }
  if (!rec_ || t + 1e-9 < next_) return;
  const PeopleRecord& pr = rec.people;
  const sim::FreeView& view = framer_.update(t, framedView(s_, fovy_deg_, rec.state.base_pos, rec.object_truth_world, pr));
  markers_.clear();
  if (pr.push_on) addForceArrow(markers_, pr.push_point, pr.push_force);
  char caption[160], push[40] = "";
  if (pr.push_on) std::snprintf(push, sizeof(push), "   person's push %.1f N", pr.push_force.norm());
  std::snprintf(caption, sizeof(caption), "t = %5.1f s   %s%s%s", t, rec.robot.phase[0] ? rec.robot.phase : s_.name.c_str(), push,
                pr.object_in_flight ? "   bottle in flight" : "");
  VideoFrameInput in;
  in.t_s = t;
  in.view = &view;
  in.markers = &markers_;
  in.inset = inset;
  if (rec.robot.perception.everSeen() && rec.robot.perception.det.valid) in.detection = &rec.robot.perception.det;
  in.caption = caption;
  if (picker_.due(t)) {
    in.snapshot_label = picker_.label(rec.robot.phase);
    picker_.taken(t);
  }
  rec_->submit(d, in);
  next_ += period_;
}

bool RunVideo::close(const std::string& sheet_path, bool* sheet_written) {
  *sheet_written = false;
  if (!rec_) return false;
  const bool ok = rec_->close();
  if (!rec_->error().empty()) {
    error_ = rec_->error();
    std::fprintf(stderr, "warning: video: %s\n", error_.c_str());
  }
  std::error_code ec;  // ffmpeg's log is kept only when it says something
  namespace fs = std::filesystem;
  if (fs::exists(rec_->logPath(), ec) && fs::file_size(rec_->logPath(), ec) == 0) fs::remove(rec_->logPath(), ec);
  if (rec_->sheet().size() > 0) {
    std::string sheet_error;
    *sheet_written = rec_->sheet().write(sheet_path, 4, &sheet_error);
    if (!*sheet_written) std::fprintf(stderr, "warning: no contact sheet: %s\n", sheet_error.c_str());
  }
  return ok;
}

}  // namespace sag::app
