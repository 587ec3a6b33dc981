#include "app/runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>

#include <opencv2/core/utility.hpp>

#include "app/contact_metrics.h"
#include "app/estimation_metrics.h"
#include "app/experiment_metrics.h"
#include "app/failure_frame.h"
#include "app/interrupt.h"
#include "app/metrics.h"
#include "app/navigation_map.h"
#include "app/plots.h"
#include "app/run_log.h"
#include "app/run_mcap.h"
#include "app/run_summary.h"
#include "app/run_video.h"
#include "app/simulation.h"
#include "common/math.h"
#include "robot/model/robot_model.h"
#include "robot/vision/camera_model.h"
#include "sim/camera_sensor.h"
#include "sim/rendered_camera.h"
#include "sim/renderer.h"
#include "sim/scene_robot.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace sag::app {

namespace {

double elapsedUs(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

std::string defaultOutDir(const std::string& name) {
  char stamp[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&t));
  return "runs/" + name + "-" + stamp;
}

class Progress {
 public:
  Progress(const std::string& name, double duration, bool enabled)
      // Only for a person at a terminal: quiet when either stream goes to a file or a pipe (campaigns, CI, tee).
      : name_(name), duration_(duration), enabled_(enabled && isatty(STDOUT_FILENO) && isatty(STDERR_FILENO)),
        start_(Clock::now()) {}
  // t: simulated time reached; phase: the behaviour's current phase or node ("" when it has none).
  void update(double t, const char* phase) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double wall = elapsedUs(start_, now) * 1e-6;
    // \33[K clears the rest of the line: a shorter phase name leaves nothing of the longer one behind.
    std::fprintf(stderr, "\r[%s] sim %6.2f / %.2f s  %3.0f%%  real-time factor %.2f  %s\33[K", name_.c_str(), t,
                 duration_, 100.0 * t / duration_, wall > 0 ? t / wall : 0.0, phase && phase[0] ? phase : "");
    std::fflush(stderr);
  }
  void done() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  std::string name_;
  double duration_;
  bool enabled_;
  Clock::time_point start_, last_{};
};

// events.jsonl: one JSON object per line (and each one to run.mcap's /events).
class EventsFile {
 public:
  explicit EventsFile(const fs::path& path) : f_(path) {}
  void write(double t, const std::string& what, const nlohmann::json& extra = {}) {
    nlohmann::json e = {{"t_s", t}, {"event", what}};
    if (!extra.is_null()) e.update(extra);
    const std::string line = e.dump();
    f_ << line << "\n";
    if (mcap) mcap->event(t, line);
  }
  RunMcap* mcap = nullptr;
  // The robot's events of the tick, then what the people did during the step (also marked for the contact sheet).
  void drain(EventQueue& q, sim::People* people, RunVideo* video) {
    for (int i = 0; i < q.size(); ++i) {
      const Event& e = q[i];
      if (e.node[0]) write(e.t_s, e.what, {{"node", e.node}, {"from", e.from}, {"to", e.to}});
      else if (e.detail[0]) write(e.t_s, e.what, {{"detail", e.detail}});
      else write(e.t_s, e.what);
    }
    q.clear();
    if (!people) return;
    for (int k = 0; k < people->numEvents(); ++k) {
      const sim::PeopleEvent& e = people->event(k);
      write(e.t_s, sim::eventName(e.what), {{"person", people->script(e.person).name}});
      if (video) video->mark(e.t_s, sim::eventName(e.what));
    }
    people->clearEvents();
  }

 private:
  std::ofstream f_;
};

ExperimentMetricsParams experimentParams(const Scenario& s) {
  ExperimentMetricsParams p;
  p.max_recenter_time_s = s.success.max_recenter_time_s;
  return p;
}

// The observers of a run: each tick's record goes to every one of them.
struct Observers {
  Observers(const Scenario& s, const RunOptions& o, const fs::path& out, const mjModel* m)
      : events(out / "events.jsonl"), log((out / "log.csv").string(), s.robot.robot), metrics(s),
        experiments(experimentParams(s)),
        contacts(m),
        progress(s.name, s.sim.duration_s, o.progress) {
    if (o.video && s.outputs.video_enabled) video = std::make_unique<RunVideo>(s, m, (out / "video.mp4").string());
    if (o.mcap && s.outputs.mcap_enabled) {
      try {  // a recording that cannot start (an unwritable folder) leaves the run to go on without it
        mcap = std::make_unique<RunMcap>(s, m, (out / "run.mcap").string());
        events.mcap = mcap.get();
      } catch (const std::runtime_error& e) {
        mcap_error = e.what();
        std::fprintf(stderr, "warning: no run.mcap: %s\n", e.what());
      }
    }
    const size_t n_ticks = static_cast<size_t>(std::lround(s.sim.duration_s * 1000)) + 2;
    t_control.reserve(n_ticks);
    t_physics.reserve(n_ticks);
  }
  void onTick(Simulation& sim) {
    const TickRecord& rec = sim.record();
    (sim.frameDelivered() ? t_detect : t_control).push_back(sim.controlUs() * (sim.frameDelivered() ? 1e-3 : 1.0));
    metrics.onTick(rec);
    experiments.onTick(rec);
    estimation.onTick(rec);
    contacts.onTick(rec);
    nav_trace.onTick(rec);
    if (rec.robot.perception.new_frame) {
      metrics.onFrame(rec);
      experiments.onFrame(rec);
    }
  }
  EventsFile events;
  RunLog log;
  RunMetrics metrics;
  ExperimentMetrics experiments;
  EstimationMetrics estimation;
  ContactMetrics contacts;
  NavigationTrace nav_trace;
  std::unique_ptr<RunVideo> video;
  std::unique_ptr<RunMcap> mcap;
  std::string mcap_error;
  Progress progress;
  std::vector<double> t_control, t_physics, t_detect;
};

// How the loop ended.
struct RunEnd {
  bool fell = false, mujoco_reset = false, ran_out = false;
  int stopped_by = 0;  // the SIGINT/SIGTERM that ended the run (main's StopSignals), 0: none
  double t_end = 0;    // simulated time reached (a MuJoCo reset would rewind world.time())
  std::string reason;
};

// The run: one Simulation step per tick, then the observers.
void runLoop(Simulation& sim, Observers& obs, RunEnd& end) {
  const Scenario& s = sim.scenario();
  const long n_ticks = std::lround(s.sim.duration_s / sim.world().timestep());
  const long log_every = std::max(1L, std::lround(1.0 / (s.outputs.log_rate_hz * sim.world().timestep())));
  const TickRecord& rec = sim.record();
  long tick = 0;
  for (; tick < n_ticks; ++tick) {
    const StepStatus status = sim.step();
    obs.onTick(sim);
    obs.events.drain(sim.robot().events(), sim.world().people(), obs.video.get());
    if (status == StepStatus::Fell) {
      end.fell = true;
      end.reason = sim.fallReason();
      obs.events.write(rec.t_s, "fall", {{"reason", end.reason}});
      break;
    }
    if (tick % log_every == 0) obs.log.row(rec);
    if (obs.video) obs.video->onTick(rec, sim.world().data(), &sim.lastFrame());
    if (obs.mcap) obs.mcap->onTick(sim);
    obs.t_physics.push_back(sim.physicsUs());
    if (status == StepStatus::MujocoReset) {  // the run is void
      end.mujoco_reset = true;
      end.reason = "MuJoCo reset the state (" + sim.world().warnings().text + ")";
      obs.events.write(rec.t_s, "mujoco_reset", {{"warnings", sim.world().warnings().text}});
      end.t_end = rec.t_s;
      return;
    }
    end.t_end = sim.world().time();
    obs.progress.update(end.t_end, rec.robot.phase);
    if (status == StepStatus::BehaviourDone) return;  // a behaviour tree that ended ends the run
    if (stopSignal() != 0) {  // SIGINT/SIGTERM: the run ends with this tick, the folder is written as always
      end.stopped_by = stopSignal();
      return;
    }
  }
  end.ran_out = tick == n_ticks;
}

// The people's part of the summary: the throws and, in words, what happened to the bottle.
void summarizePeople(const sim::People& people, const std::map<std::string, bool>& checks, RunSummary& j) {
  const sim::PeopleCounters& pc = people.counters();
  nlohmann::json th = nlohmann::json::array();
  static const char* kOutcome[] = {"pending", "skipped", "in flight", "caught", "dropped", "missed"};
  std::string story;
  for (int k = 0; k < people.numThrows(); ++k) {
    const sim::ThrowRecord& r = people.throwRecord(k);
    th.push_back({{"from", people.script(r.from).name}, {"to", people.script(r.to).name},
                  {"release_s", r.t_release}, {"flight_s", r.flight_s},
                  {"outcome", kOutcome[static_cast<int>(r.outcome)]}});
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%s%s threw the bottle to %s at %.2f s (%.2f s flight): %s", story.empty() ? "" : "; ",
                  people.script(r.from).name.c_str(), people.script(r.to).name.c_str(), r.t_release, r.flight_s,
                  r.outcome == sim::ThrowRecord::Outcome::kCaught    ? "caught"
                  : r.outcome == sim::ThrowRecord::Outcome::kDropped ? "dropped on the floor"
                  : r.outcome == sim::ThrowRecord::Outcome::kMissed  ? "missed, it lies somewhere else"
                  : r.outcome == sim::ThrowRecord::Outcome::kSkipped ? "skipped (the thrower did not hold it)"
                                                                     : "not over at the end");
    story += buf;
  }
  if (pc.handovers > 0) story += std::string(story.empty() ? "" : "; ") + "handed over into the gripper";
  if (const auto g = checks.find("grasped"); g != checks.end()) {
    story += std::string(story.empty() ? "" : "; ") +
             (g->second ? "the robot holds the bottle" : "the robot does not hold the bottle");
  }
  j.people_outcome = story;
  j.metrics["people"] = {{"throws", pc.throws}, {"catches", pc.catches}, {"drops", pc.drops}, {"misses", pc.misses},
                         {"skipped_throws", pc.skipped}, {"handovers", pc.handovers}, {"throw_log", th}};
}

// The supervisor's part: its state and each monitor's counts; a monitor configured to fail the run adds its check.
void summarizeSupervisor(const control::SupervisorParams& sp, const RobotDescription& robot, const RobotReport& rep,
                         RunSummary& j) {
  j.supervisor.state = rep.damping ? "damping" : "ok";
  j.supervisor.reason = std::string(control::toString(rep.trip_reason));
  if (rep.damping) j.supervisor.trip_s = rep.trip_s;
  long violation_ticks = 0;
  for (int i = 0; i < control::kNumMonitors; ++i) {
    const auto id = static_cast<control::Monitor>(i);
    const control::MonitorStats& ms = rep.monitors[i];
    const control::MonitorParams& mp = sp.monitors[i];
    const std::string name(control::toString(id));
    MonitorSummary& e = j.supervisor.monitors[name];
    e = MonitorSummary{};
    e.enabled = mp.enabled;
    e.fail = mp.fail;
    e.ticks = ms.ticks;
    e.episodes = ms.episodes;
    e.acted_ticks = ms.acted;
    const bool has_unit = !control::unitOf(id).empty();
    if (has_unit) {
      e.limit = mp.limit;
      e.unit = std::string(control::unitOf(id));
    }
    if (ms.ticks > 0) {
      e.first_s = ms.first_s;
      if (has_unit) e.worst_excess = ms.worst;
      if (ms.worst_index >= 0) {
        e.worst_at = id == control::Monitor::FootForce ? robot.legName(ms.worst_index) : robot.jointName(ms.worst_index);
      }
    }
    violation_ticks += mp.enabled ? ms.ticks : 0;
    if (mp.enabled && mp.fail) j.checks["monitor_" + name] = ms.ticks == 0;
  }
  j.metrics["monitor_violation_ticks"] = violation_ticks;
  const long qp_failed = rep.monitors[static_cast<int>(control::Monitor::QpInfeasible)].ticks +
                         rep.monitors[static_cast<int>(control::Monitor::QpIterations)].ticks;
  if (rep.wbc.has_qp) j.metrics["qp_failed_ticks"] = qp_failed;
  if (qp_failed > 0) {
    j.supervisor.qp_note = "the trunk QP failed in " + std::to_string(qp_failed) +
                           " ticks (infeasible or iteration cap): its best effort was applied";
  }
}

// The timings and the camera's frames: captured = delivered + dropped + overwritten + in flight at the end; what
// the robot saw of them (processed; missing: frame periods without a frame, vision/frame_timing.h).
void summarizeTiming(const Observers& obs, const sim::RenderedCamera* camera, const RobotReport& rep,
                     double camera_rate_hz, RunSummary& j) {
  const VideoRecorder* video = obs.video ? obs.video->recorder() : nullptr;
  RunSummary::Timing& t = j.timing;
  t.control_tick_us = StatsSummary::of(obs.t_control, "us");
  t.physics_step_us = StatsSummary::of(obs.t_physics, "us");
  t.camera_render_ms = StatsSummary::of(camera ? camera->renderMs() : std::vector<double>{}, "ms");
  t.detection_ms = StatsSummary::of(obs.t_detect, "ms");
  // "egl" (surfaceless, Mesa's software rasteriser), "egl-gpu" (an EGL GPU device) or "osmesa".
  t.render_backend = camera  ? std::string(camera->backend()) + (camera->gpu() ? "-gpu" : "")
                     : video ? video->backend()
                             : std::string("none");
  t.render_device = camera ? camera->device() : video ? video->device() : std::string();
  t.render_threads = camera ? camera->threads() : 0;
  t.camera_wait_s = camera ? camera->waitedS() : 0.0;
  // The video (app/video_recorder.h): on its own thread unless video.render_thread is false.
  t.video_thread = video && video->threaded();
  t.video_frame_ms = StatsSummary::of(video ? video->frameMs() : std::vector<double>{}, "ms");
  t.video_wait_s = video ? video->waitedS() : 0.0;
  // Issue 12's measure of the loop's overhead: 1 when the run costs no more than rendering its camera frames
  // one after the other (real-time factor x frames per simulated second x median render time).
  if (camera && t.camera_render_ms.median) {
    j.render_bound_efficiency = j.real_time_factor * camera_rate_hz * *t.camera_render_ms.median * 1e-3;
  }
  const sim::CameraSensor* cs = camera ? &camera->sensor() : nullptr;
  const vision::PerceptionOut& perc = rep.perception;
  j.camera_frames = {cs ? cs->captured() : 0, cs ? cs->delivered() : 0, cs ? cs->dropped() : 0,
                     cs ? cs->overwritten() : 0, cs ? cs->inFlight() : 0, perc.frames, perc.frames_missing_total,
                     perc.late_gaps, rep.wbc.servo_decays, perc.max_gap_s};
}

// Ends run.mcap (its thread writes what is queued, then the summary section).
RunSummary::Mcap closeMcap(Observers& obs, const RunOptions& o, const Scenario& s, const fs::path& out) {
  RunSummary::Mcap m;
  if (!obs.mcap) {
    m.file = o.mcap && s.outputs.mcap_enabled ? "failed: " + obs.mcap_error : "disabled";
    return m;
  }
  obs.events.mcap = nullptr;
  const bool ok = obs.mcap->close();
  m.messages = obs.mcap->counts();
  m.wait_s = obs.mcap->waitedS();
  m.write_s = obs.mcap->writeMs() * 1e-3;
  std::error_code ec;
  m.size_mb = static_cast<double>(fs::file_size(out / "run.mcap", ec)) / 1e6;
  m.file = ok ? "run.mcap" : "failed: " + obs.mcap->error();
  if (!ok) std::fprintf(stderr, "warning: run.mcap: %s\n", obs.mcap->error().c_str());
  return m;
}

// The summary of a run that reached its end (a fall, a reset, a signal or the last tick).
RunSummary summarize(Simulation& sim, Observers& obs, const RunEnd& end, const sim::RenderedCamera* camera,
                     double wall) {
  const Scenario& s = sim.scenario();
  const sim::World& world = sim.world();
  const RobotReport& rep = sim.report();
  const TickRecord& rec = sim.record();
  RunSummary j;
  j.scenario = s.name;
  j.scenario_file = s.file;
  j.description = s.description;
  j.seed = s.sim.seed;
  j.sim_time_s = end.t_end;
  j.wall_time_s = wall;
  j.real_time_factor = wall > 0 ? end.t_end / wall : 0.0;
  j.completed = !end.fell && !end.mujoco_reset && !end.stopped_by && (end.ran_out || rep.finished);
  j.interrupted = end.stopped_by != 0;
  if (end.stopped_by) j.signal = signalName(end.stopped_by);
  j.fell = end.fell;
  j.mujoco_reset = end.mujoco_reset;
  j.fall_reason = end.reason;
  if (rep.damping && j.fall_reason.empty()) j.fall_reason = std::string(control::toString(rep.trip_reason));

  nlohmann::json checks = nlohmann::json::object();
  obs.metrics.finish(world.measure().state.base_pos, end.t_end, end.fell, j.metrics, checks);
  obs.experiments.finish(end.t_end, checks.contains("recentred"), j.metrics, checks);
  j.checks = checks.get<std::map<std::string, bool>>();
  j.metrics["max_base_tilt_deg"] = j.metrics["max_tilt_deg"];
  if (const sim::People* people = world.people()) summarizePeople(*people, j.checks, j);
  if (j.checks.count("behaviour")) j.checks["behaviour"] = rep.succeeded;
  if (j.checks.count("no_collision")) j.checks["no_collision"] = !obs.contacts.collided();
  j.metrics["torque_saturations"] = sim.saturated();
  if (rec.robot.wbc.has_qp) j.metrics["command_clamped_ticks"] = rec.robot.wbc.clamped_commands;
  j.metrics["supervisor"] = std::string(control::toString(rep.trip_reason));
  summarizeSupervisor(s.robot.wbc.supervisor, s.robot.robot, rep, j);
  if (sim.robot().events().overflowed() > 0) j.metrics["events_dropped"] = sim.robot().events().overflowed();
  const sim::WarningReport warn = world.warnings();
  bool all_checks = true;
  for (const auto& [k, v] : j.checks) all_checks &= v;
  j.success = j.completed && !rep.damping && warn.total == 0 && all_checks;

  j.estimation = obs.estimation.summary();
  j.contacts = obs.contacts.summary();
  j.metrics["robot_obstacle_contacts"] = j.contacts["robot_obstacle"];  // per trial, for campaigns' statistics
  if (s.sim.room.enabled) j.scene = roomSummary(s.sim.room_scene);
  j.estimation["imu"] = sim::toString(s.sim.imu.profile);  // what the robot's sensors were (sensors.*)
  j.estimation["joint_sensors"] = s.sim.joint_sensors.enabled;
  j.faults = faultsSummary(s);
  for (size_t k = 0; k < s.sim.faults.kicks.size(); ++k) {  // the impulse each kick gave: the world's mass x dv
    j.faults["world"]["kicks"][k]["impulse_ns"] = world.robotMass() * s.sim.faults.kicks[k].delta_v_mps.norm();
  }
  if (rep.tree) {
    const behavior::SagStats& st = rep.sag;
    auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    j.behaviour = RunSummary::Behaviour{s.robot.behaviour.tree.file,
                                        rep.finished ? (rep.succeeded ? "SUCCESS" : "FAILURE") : "RUNNING at the end",
                                        rep.failure};
    j.metrics["time_to_detect_s"] = num(st.time_to_detect_s);
    j.metrics["time_to_grasp_s"] = num(st.time_to_grasp_s);
    j.metrics["object_losses"] = st.object_losses;
    j.metrics["grasp_attempts"] = st.grasp_attempts;
    j.metrics["lying_grasps"] = st.lying_grasps;
    j.metrics["search_turns"] = st.search_turns;
    if (s.robot.navigation.enabled) {
      j.metrics["navigation"] = {{"path_walks", st.path_walks},
                                 {"path_planned_m", st.path_planned_m},
                                 {"vantage_walks", st.vantage_walks},
                                 {"occlusion_waits", st.occlusion_waits},
                                 {"plans", rep.plans},
                                 {"last_plan", rep.plans > 0 ? navigation::toString(rep.plan_status) : "none"}};
    }
    // What decided the grasp (the robot's computer: its gripper's status) and what checks it (the harness).
    const behavior::GraspParams& g = s.robot.behaviour.tree.sag.grasp;
    j.metrics["grasp_decision"] = {
        {"by", "the gripper's status: stopped on an object while closing, the opening within object_width_m +- "
               "width_tol_m (sag.grasp.*)"},
        {"opening_m", num(st.grasp_opening_m)},
        {"object_width_m", g.object_width_m},
        {"width_tol_m", g.width_tol_m},
        {"checked_by", "the simulator: both pads on the object above success.pad_contact_n and lifted "
                       "success.min_lift_m for success.hold_s (the grasped check)"}};
    if (!j.success && j.fall_reason.empty()) j.fall_reason = rep.failure;
  }
  j.mujoco_warnings = warn.total;
  j.mujoco_warnings_detail = warn.text;
  const Criteria& crit = s.success;
  j.criteria = {{"max_base_height_error_m", crit.max_base_height_error_m}, {"max_tilt_deg", crit.max_tilt_deg},
                {"max_drift_m", crit.max_drift_m}, {"speed_tolerance_rel", crit.speed_tolerance_rel},
                {"heading_tolerance_deg", crit.heading_tolerance_deg},
                {"stiffness_tolerance_rel", crit.stiffness_tolerance_rel},
                {"max_wrist_error_mm", crit.max_wrist_error_mm}, {"no_mujoco_warnings", true}, {"no_fall", true}};
  summarizeTiming(obs, camera, rep, s.sim.camera_sensor.rate_hz, j);
  if (rec.robot.perception.everSeen()) {
    // Evaluation only (the controllers never see it): the estimate is the visible front surface's centre,
    // so about one bottle radius (0.033 m) short of the body's axis along the view.
    j.metrics["object_position_error_m"] = (rec.robot.perception.object_world - rec.object_truth_world).norm();
  }
  return j;
}

// The run, once its folder exists: the loop, then the files written at its end (summary, plots, sheet).
RunResult runIn(Simulation& sim, const RunOptions& o, RunResult result, RunEnd& end) {
  const Scenario& s = sim.scenario();
  const fs::path out(result.out_dir);
  std::ofstream(out / "config.yaml") << "# exact configuration of this run (scenario " << s.file << ")\n"
                                     << s.config.dump();
  // The camera renders on its own threads (sim/rendered_camera.h), the video on its own (app/video_recorder.h).
  std::unique_ptr<sim::RenderedCamera> camera;
  if (s.sim.camera_enabled) {
    const int cam_id = sim.world().robotIds().camera;
    camera = std::make_unique<sim::RenderedCamera>(sim.world().model(), cam_id, s.sim.camera_width,
                                                   s.sim.camera_height, s.sim.camera_render_threads,
                                                   s.sim.camera_sensor, s.sim.camera_textures);
    camera->reserveTimings(static_cast<size_t>(s.sim.duration_s * s.sim.camera_sensor.rate_hz) + 2);
  }
  sim.setFrameSource(camera.get());
  Observers obs(s, o, out, sim.world().model());
  sim.keepFrames((obs.video && obs.video->open()) || obs.mcap, obs.mcap != nullptr);
  obs.events.write(0.0, "start", {{"scenario", s.name}});

  const auto wall_start = Clock::now();
  runLoop(sim, obs, end);
  obs.progress.done();
  if (end.stopped_by) {
    std::fprintf(stderr, "sag: %s: stopped at t = %.3f s simulated, writing %s\n", signalName(end.stopped_by),
                 end.t_end, result.out_dir.c_str());
    obs.events.write(end.t_end, "interrupted", {{"signal", signalName(end.stopped_by)}});
  }
  const double wall = elapsedUs(wall_start, Clock::now()) * 1e-6;
  bool sheet = false;
  const bool want_video = o.video && s.outputs.video_enabled;
  const bool video_ok = obs.video && obs.video->close((out / "contact_sheet.png").string(), &sheet);
  RunSummary j = summarize(sim, obs, end, camera.get(), wall);
  obs.events.write(end.t_end, "end", {{"success", j.success}});
  j.mcap = closeMcap(obs, o, s, out);
  j.video = video_ok ? "video.mp4" : (want_video ? "failed: " + obs.video->error() : "disabled");
  if (sheet) j.contact_sheet = "contact_sheet.png";
  obs.log.close();
  std::string plot_error;
  PlotOptions po;
  po.nameJoints(s.robot.robot);
  po.with_vision = j.metrics.contains("feature_err_initial");
  po.with_tree = s.robot.behaviour.kind == BehaviourParams::Kind::Tree;
  po.with_people = !s.sim.people.empty();
  po.with_push = j.metrics.contains("pushes");
  if (o.plots) j.plots = writePlots(out.string(), po, &plot_error);
  if (o.plots && po.with_tree && s.robot.navigation.enabled) {
    const sim::RoomScene* room = s.sim.room.enabled ? &s.sim.room_scene : nullptr;
    if (writeNavigationMap((out / "navigation_map.png").string(), sim.robot().navigator(), obs.nav_trace,
                           sim.record().robot.perception.object_world, room, &plot_error)) {
      j.plots.push_back("navigation_map.png");
    }
  }
  if (!plot_error.empty()) std::fprintf(stderr, "warning: no plots: %s\n", plot_error.c_str());
  if (!j.success && !end.stopped_by) {
    std::string why = j.fall_reason;
    for (const auto& [check, ok] : j.checks) {
      if (!ok) why += std::string(why.empty() ? "" : "; ") + "check " + check + " failed";
    }
    std::string frame_error;
    if (writeFailureFrame((out / "failure_frame.png").string(), s, sim.world().model(), sim.world().data(),
                          sim.record(), why, &frame_error)) {
      j.failure_frame = "failure_frame.png";
    } else {
      std::fprintf(stderr, "warning: no failure frame: %s\n", frame_error.c_str());
    }
  }
  writeSummary(out.string(), j);
  result.success = j.success;
  result.signal = end.stopped_by;
  result.summary = j;
  return result;
}

}  // namespace

RunResult runScenario(const Scenario& s, const RunOptions& o) {
  // One OpenCV thread: the segmentation then makes one small allocation per frame (cv::connectedComponents'
  // table) instead of a load-dependent number, and leaves the second core to the simulation.
  cv::setNumThreads(1);
  // Everything that can fail on bad input happens before the run folder exists.
  Simulation sim(s);  // the world, the robot's computer (perception, behaviour, whole-body controller)

  RunResult result;
  result.out_dir = o.out_dir.empty() ? defaultOutDir(s.name) : o.out_dir;
  const std::string out_dir = result.out_dir;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("--out " + out_dir + ": cannot create the run folder: " + ec.message());
  RunEnd end;  // kept up to date by the loop, for the summary of an exception
  const auto wall_start = Clock::now();
  try {
    return runIn(sim, o, std::move(result), end);
  } catch (const std::exception& e) {
    // An exception inside the run (the run's objects are gone: the log flushed, ffmpeg waited for): the folder
    // still says what happened. The caller maps the exception to the exit code (exitCodeFor).
    RunSummary j;
    j.scenario = s.name;
    j.scenario_file = s.file;
    j.seed = s.sim.seed;
    j.sim_time_s = end.t_end;
    j.wall_time_s = elapsedUs(wall_start, Clock::now()) * 1e-6;
    j.faults = faultsSummary(s);
    j.error = e.what();
    writeSummary(out_dir, j);
    throw;
  }
}

void renderScenario(const Scenario& s, const std::string& out_dir) {
  fs::create_directories(out_dir);
  const SimSetup& sim = s.sim;
  const OutputSetup& outs = s.outputs;
  sim::World world(sim.scene_path, s.robot.robot);
  setUpWorld(s, world);
  sim::Renderer renderer(world.model(), std::max(sim.camera_width, outs.video_width),
                         std::max(sim.camera_height, outs.video_height));
  const int cam_id = world.robotIds().camera;
  std::vector<uint8_t> rgb;
  // The same framing as the run's video: the robot, the bottle and the people in view.
  PeopleRecord pr;
  Eigen::Vector3d attach = Eigen::Vector3d::Zero();
  if (const sim::People* people = world.people()) recordPeople(*people, 0.0, pr, attach);
  const int bottle = world.bodyId("bottle");
  const Eigen::Vector3d object = Eigen::Map<const Eigen::Vector3d>(world.data()->xpos + 3 * bottle);
  renderer.renderView(world.data(), framedView(s, renderer.viewFovyDeg(), world.measure().state.base_pos, object, pr),
                      outs.video_width, outs.video_height, rgb);
  sim::writePng((fs::path(out_dir) / "scene.png").string(), rgb, outs.video_width, outs.video_height);
  sim::RgbdFrame frame;
  sim::CameraScene scene(world.model(), sim.camera_textures);  // what the robot's camera sees
  scene.update(world.data(), cam_id);
  renderer.renderCamera(scene, sim.camera_width, sim.camera_height, frame);
  sim::writePng((fs::path(out_dir) / "camera_rgb.png").string(), frame.rgb, frame.width, frame.height);
  sim::writeDepthPng16((fs::path(out_dir) / "camera_depth.png").string(), frame.depth_m, frame.width, frame.height);
}

nlohmann::json robotInfo(const RobotDescription& robot, const std::string& arena_path) {
  const std::string scene_path = sim::sceneWithRobot(arena_path, robot);
  sim::World world(scene_path, robot);
  const mjModel* m = world.model();
  RobotModel model(robot);
  nlohmann::json j;
  j["robot"] = {{"name", robot.name}, {"summary", robot.summary}, {"description", robot.file}};
  j["scene"] = scene_path;
  j["robot_model"] = robot.model_file;
  j["total_mass_kg"] = model.totalMass();
  const int arm = static_cast<int>(robot.arm_joints.size());
  j["dofs"] = {{"total", model.mjmodel()->nv}, {"base", 6}, {"legs", kNumLegJoints}, {"arm", arm},
               {"shelbow", robot.numShelbowJoints()}, {"wrist", robot.wrist_joints}, {"gripper", kNumGripperJoints}};
  j["timestep_s"] = m->opt.timestep;
  nlohmann::json joints = nlohmann::json::array();
  for (int k = 0; k < kNumJoints; ++k) {
    if (!robot.hasJoint(k)) continue;  // an empty arm slot
    const std::string& name = robot.jointName(k);
    const int id = world.robotIds().joint[k];
    nlohmann::json jj = {{"name", name}, {"type", m->jnt_type[id] == mjJNT_SLIDE ? "slide" : "hinge"}};
    if (m->jnt_limited[id]) {
      jj["range"] = {m->jnt_range[2 * id], m->jnt_range[2 * id + 1]};
    } else {
      jj["range"] = "continuous";
    }
    jj["velocity_limit"] = m->nuser_jnt > 0 ? m->jnt_user[id * m->nuser_jnt] : 0.0;
    joints.push_back(jj);
  }
  j["joints"] = joints;
  nlohmann::json acts = nlohmann::json::array();
  for (int a = 0; a < kNumActuators; ++a) {
    const int id = world.robotIds().actuator[a];
    if (id < 0) continue;  // an empty arm slot
    const std::string name = robot.actuatorName(m, a);
    const int trn = m->actuator_trnid[2 * id];
    const bool tendon = m->actuator_trntype[id] == mjTRN_TENDON;
    acts.push_back({{"name", name},
                    {"target", mj_id2name(m, tendon ? mjOBJ_TENDON : mjOBJ_JOINT, trn)},
                    {"target_type", tendon ? "tendon" : "joint"},
                    {"limit", world.actuatorLimit(a)},
                    {"unit", tendon ? "N" : "N m"}});
  }
  j["actuators"] = acts;
  const int cam_id = world.robotIds().camera;
  const vision::CameraIntrinsics K = vision::cameraIntrinsics(m, cam_id, 640, 480);
  j["camera"] = {{"name", robot.camera}, {"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy},
                 {"cx", K.cx}, {"cy", K.cy}, {"fovy_deg", m->cam_fovy[cam_id]}, {"near_m", K.near_m},
                 {"far_m", K.far_m}, {"frame", "optical: z forward, x right, y down"}};
  return j;
}

}  // namespace sag::app
