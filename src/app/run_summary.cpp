#include "app/run_summary.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace sag::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
template <class T>
void get(const json& j, const char* key, T& out) {
  if (j.contains(key) && !j[key].is_null()) j[key].get_to(out);
}
template <class T>
void get(const json& j, const char* key, std::optional<T>& out) {
  if (j.contains(key) && !j[key].is_null()) out = j[key].get<T>();
}

json statsJson(const StatsSummary& s) {
  json j = {{"unit", s.unit}, {"samples", s.samples}, {"median", optional(s.median)}, {"p99", optional(s.p99)}};
  if (s.max) j["max"] = *s.max;
  return j;
}
void statsFrom(const json& j, StatsSummary& s) {
  get(j, "unit", s.unit);
  get(j, "samples", s.samples);
  get(j, "median", s.median);
  get(j, "p99", s.p99);
  get(j, "max", s.max);
}

json monitorJson(const MonitorSummary& m) {
  json e = {{"enabled", m.enabled}, {"fail", m.fail}, {"ticks", m.ticks}, {"episodes", m.episodes},
            {"acted_ticks", m.acted_ticks}};
  if (m.limit) e["limit"] = *m.limit;
  if (!m.unit.empty()) e["unit"] = m.unit;
  if (m.first_s) e["first_s"] = *m.first_s;
  if (m.worst_excess) e["worst_excess"] = *m.worst_excess;
  if (!m.worst_at.empty()) e["worst_at"] = m.worst_at;
  return e;
}
void monitorFrom(const json& j, MonitorSummary& m) {
  get(j, "enabled", m.enabled);
  get(j, "fail", m.fail);
  get(j, "ticks", m.ticks);
  get(j, "episodes", m.episodes);
  get(j, "acted_ticks", m.acted_ticks);
  get(j, "limit", m.limit);
  get(j, "unit", m.unit);
  get(j, "first_s", m.first_s);
  get(j, "worst_excess", m.worst_excess);
  get(j, "worst_at", m.worst_at);
}

json timingJson(const RunSummary::Timing& t) {
  return {{"control_tick_us", statsJson(t.control_tick_us)},   {"physics_step_us", statsJson(t.physics_step_us)},
          {"camera_render_ms", statsJson(t.camera_render_ms)}, {"detection_ms", statsJson(t.detection_ms)},
          {"render_backend", t.render_backend},                {"render_device", t.render_device},
          {"render_threads", t.render_threads},                {"camera_wait_s", t.camera_wait_s},
          {"video_thread", t.video_thread},                    {"video_frame_ms", statsJson(t.video_frame_ms)},
          {"video_wait_s", t.video_wait_s}};
}
void timingFrom(const json& j, RunSummary::Timing& t) {
  if (j.contains("control_tick_us")) statsFrom(j["control_tick_us"], t.control_tick_us);
  if (j.contains("physics_step_us")) statsFrom(j["physics_step_us"], t.physics_step_us);
  if (j.contains("camera_render_ms")) statsFrom(j["camera_render_ms"], t.camera_render_ms);
  if (j.contains("detection_ms")) statsFrom(j["detection_ms"], t.detection_ms);
  if (j.contains("video_frame_ms")) statsFrom(j["video_frame_ms"], t.video_frame_ms);
  get(j, "render_backend", t.render_backend);
  get(j, "render_device", t.render_device);
  get(j, "render_threads", t.render_threads);
  get(j, "camera_wait_s", t.camera_wait_s);
  get(j, "video_thread", t.video_thread);
  get(j, "video_wait_s", t.video_wait_s);
}

json framesJson(const RunSummary::CameraFrames& f) {
  return {{"captured", f.captured},   {"delivered", f.delivered}, {"dropped", f.dropped},
          {"overwritten", f.overwritten}, {"in_flight", f.in_flight}, {"processed", f.processed},
          {"missing", f.missing},     {"late_gaps", f.late_gaps}, {"max_gap_s", f.max_gap_s},
          {"servo_decays", f.servo_decays}};
}
void framesFrom(const json& j, RunSummary::CameraFrames& f) {
  get(j, "captured", f.captured);
  get(j, "delivered", f.delivered);
  get(j, "dropped", f.dropped);
  get(j, "overwritten", f.overwritten);
  get(j, "in_flight", f.in_flight);
  get(j, "processed", f.processed);
  get(j, "missing", f.missing);
  get(j, "late_gaps", f.late_gaps);
  get(j, "max_gap_s", f.max_gap_s);
  get(j, "servo_decays", f.servo_decays);
}

}  // namespace

StatsSummary StatsSummary::of(std::vector<double> v, const char* unit) {
  StatsSummary s;
  s.unit = unit;
  s.samples = static_cast<long>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()))];
  s.max = v.back();
  return s;
}

void to_json(json& j, const RunSummary& s) {
  j = {{"scenario", s.scenario},       {"scenario_file", s.scenario_file}, {"seed", s.seed},
       {"sim_time_s", s.sim_time_s},   {"wall_time_s", s.wall_time_s},     {"completed", s.completed},
       {"interrupted", s.interrupted}, {"success", s.success},             {"faults", s.faults},
       {"estimation", s.estimation}, {"contacts", s.contacts}};
  if (!s.scene.empty()) j["scene"] = s.scene;
  if (s.error) {
    j["error"] = *s.error;
    return;
  }
  j["description"] = s.description;
  j["real_time_factor"] = s.real_time_factor;
  if (s.interrupted) j["signal"] = s.signal;
  j["fell"] = s.fell;
  j["fall_reason"] = s.fall_reason;
  j["mujoco_reset"] = s.mujoco_reset;
  if (s.behaviour) {
    j["behaviour"] = {{"tree", s.behaviour->tree}, {"result", s.behaviour->result}, {"failure", s.behaviour->failure}};
  }
  if (s.people_outcome) j["people_outcome"] = *s.people_outcome;
  json mon = json::object();
  for (const auto& [name, m] : s.supervisor.monitors) mon[name] = monitorJson(m);
  j["supervisor"] = {{"state", s.supervisor.state}, {"reason", s.supervisor.reason},
                     {"trip_s", optional(s.supervisor.trip_s)}, {"monitors", mon}};
  if (!s.supervisor.qp_note.empty()) j["supervisor"]["qp_note"] = s.supervisor.qp_note;
  j["mujoco_warnings"] = s.mujoco_warnings;
  j["mujoco_warnings_detail"] = s.mujoco_warnings_detail;
  j["metrics"] = s.metrics;
  j["checks"] = s.checks;
  j["criteria"] = s.criteria;
  j["timing"] = timingJson(s.timing);
  if (s.render_bound_efficiency) j["render_bound_efficiency"] = *s.render_bound_efficiency;
  j["video"] = s.video;
  if (s.contact_sheet) j["contact_sheet"] = *s.contact_sheet;
  j["mcap"] = {{"file", s.mcap.file}, {"messages", s.mcap.messages}, {"size_mb", s.mcap.size_mb},
               {"wait_s", s.mcap.wait_s}, {"write_s", s.mcap.write_s}};
  if (s.failure_frame) j["failure_frame"] = *s.failure_frame;
  j["plots"] = s.plots;
  j["camera_frames"] = framesJson(s.camera_frames);
}

void from_json(const json& j, RunSummary& s) {
  get(j, "scenario", s.scenario);
  get(j, "scenario_file", s.scenario_file);
  get(j, "description", s.description);
  get(j, "seed", s.seed);
  get(j, "sim_time_s", s.sim_time_s);
  get(j, "wall_time_s", s.wall_time_s);
  get(j, "real_time_factor", s.real_time_factor);
  get(j, "completed", s.completed);
  get(j, "interrupted", s.interrupted);
  get(j, "signal", s.signal);
  get(j, "success", s.success);
  get(j, "fell", s.fell);
  get(j, "fall_reason", s.fall_reason);
  get(j, "mujoco_reset", s.mujoco_reset);
  get(j, "faults", s.faults);
  get(j, "estimation", s.estimation);
  get(j, "contacts", s.contacts);
  get(j, "scene", s.scene);
  if (j.contains("behaviour") && j["behaviour"].is_object()) {
    RunSummary::Behaviour b;
    get(j["behaviour"], "tree", b.tree);
    get(j["behaviour"], "result", b.result);
    get(j["behaviour"], "failure", b.failure);
    s.behaviour = b;
  }
  get(j, "people_outcome", s.people_outcome);
  if (j.contains("supervisor") && j["supervisor"].is_object()) {
    const json& sj = j["supervisor"];
    get(sj, "state", s.supervisor.state);
    get(sj, "reason", s.supervisor.reason);
    get(sj, "trip_s", s.supervisor.trip_s);
    get(sj, "qp_note", s.supervisor.qp_note);
    if (sj.contains("monitors")) {
      for (const auto& [name, m] : sj["monitors"].items()) monitorFrom(m, s.supervisor.monitors[name]);
    }
  }
  get(j, "mujoco_warnings", s.mujoco_warnings);
  get(j, "mujoco_warnings_detail", s.mujoco_warnings_detail);
  get(j, "metrics", s.metrics);
  get(j, "checks", s.checks);
  get(j, "criteria", s.criteria);
  if (j.contains("timing")) timingFrom(j["timing"], s.timing);
  get(j, "render_bound_efficiency", s.render_bound_efficiency);
  get(j, "video", s.video);
  get(j, "contact_sheet", s.contact_sheet);
  if (j.contains("mcap")) {
    const json& m = j["mcap"];
    get(m, "file", s.mcap.file);
    get(m, "messages", s.mcap.messages);
    get(m, "size_mb", s.mcap.size_mb);
    get(m, "wait_s", s.mcap.wait_s);
    get(m, "write_s", s.mcap.write_s);
  }
  get(j, "failure_frame", s.failure_frame);
  get(j, "plots", s.plots);
  if (j.contains("camera_frames")) framesFrom(j["camera_frames"], s.camera_frames);
  get(j, "error", s.error);
}

void writeSummary(const std::string& dir, const RunSummary& s) {
  const fs::path tmp = fs::path(dir) / "summary.json.tmp";
  std::ofstream(tmp) << json(s).dump(2) << "\n";
  std::error_code ec;
  fs::rename(tmp, fs::path(dir) / "summary.json", ec);
  if (ec) std::fprintf(stderr, "warning: cannot write %s/summary.json: %s\n", dir.c_str(), ec.message().c_str());
}

}  // namespace sag::app
