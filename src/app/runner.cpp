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

#include "app/closed_loop.h"
#include "app/experiment_metrics.h"
#include "app/interrupt.h"
#include "app/metrics.h"
#include "app/stages.h"
#include "app/setup.h"
#include "common/math.h"
#include "model/robot_model.h"
#include "app/plots.h"
#include "app/run_log.h"
#include "app/video_overlay.h"
#include "app/video_recorder.h"
#include "sim/camera_sensor.h"
#include "sim/rendered_camera.h"
#include "sim/renderer.h"
#include "vision/camera_model.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace sag::app {

namespace {

double elapsedUs(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

nlohmann::json stats(std::vector<double> v, const char* unit) {
  nlohmann::json j;
  j["unit"] = unit;
  j["samples"] = v.size();
  if (v.empty()) {
    j["median"] = nullptr;
    j["p99"] = nullptr;
    return j;
  }
  std::sort(v.begin(), v.end());
  j["median"] = v[v.size() / 2];
  j["p99"] = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()))];
  j["max"] = v.back();
  return j;
}

std::string defaultOutDir(const std::string& name) {
  char stamp[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&t));
  return "runs/" + name + "-" + stamp;
}

sim::FreeView viewOf(const Scenario& s, const Eigen::Vector3d& target) {
  sim::FreeView v{};
  for (int i = 0; i < 3; ++i) v.lookat[i] = target[i];
  v.distance = s.outputs.view_distance_m;
  v.azimuth_deg = s.outputs.view_azimuth_deg;
  v.elevation_deg = s.outputs.view_elevation_deg;
  return v;
}

// The people's state of this tick, for the metrics, the log and the video (evaluation data).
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

// The external view that frames the robot, the object and the people (standing point and hand of each).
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

// The estimate's error against the truth over the run (state faults on), RMS per quantity, for the summary; ticks
// where the estimate is not finite (a dropout) are counted, not averaged.
struct EstimateError {
  double rot2 = 0, w2 = 0, v2 = 0, q2 = 0;
  long n = 0, nonfinite = 0;
  void add(const RobotState& truth, const RobotState& est) {
    const Eigen::Quaterniond dq = truth.base_quat.conjugate() * est.base_quat;
    const double rot = 2 * std::atan2(dq.vec().norm(), std::fabs(dq.w()));
    const double w = (est.base_angvel_body - truth.base_angvel_body).norm();
    const double v = (est.base_linvel_world - truth.base_linvel_world).norm();
    const double q = (est.q - truth.q).head<kNumLegJoints + kNumArmJoints>().norm();
    if (!std::isfinite(rot + w + v + q)) {
      ++nonfinite;
      return;
    }
    rot2 += rot * rot;
    w2 += w * w;
    v2 += v * v;
    q2 += q * q;
    ++n;
  }
  nlohmann::json json() const {
    auto rms = [&](double s2) { return n > 0 ? std::sqrt(s2 / n) : 0.0; };
    return {{"orientation_rad", rms(rot2)}, {"angvel_radps", rms(w2)}, {"linvel_mps", rms(v2)},
            {"q_norm_rad", rms(q2)}, {"nonfinite_ticks", nonfinite}};
  }
};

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

// summary.json whole or not at all (a reader, e.g. a campaign, never sees half of it): a temporary file, renamed.
void writeSummary(const fs::path& out, const nlohmann::json& j) {
  const fs::path tmp = out / "summary.json.tmp";
  std::ofstream(tmp) << j.dump(2) << "\n";
  std::error_code ec;
  fs::rename(tmp, out / "summary.json", ec);
  if (ec) std::fprintf(stderr, "warning: cannot write %s: %s\n", (out / "summary.json").c_str(), ec.message().c_str());
}

// The run, once its folder exists. t_end: the simulated time reached, kept up to date for runScenario's summary of
// an exception.
RunResult runInFolder(const Scenario& s, const RunOptions& o, sim::World& world, RobotModel& model,
                      RobotStages& robot, RunResult result, double& t_end) {
  const SimSetup& sim = s.sim;
  const OutputSetup& outs = s.outputs;
  const int cam_id = mj_name2id(world.model(), mjOBJ_CAMERA, kCameraName);
  const int bottle = world.bodyId("bottle");
  EventQueue& events = robot.events();
  const fs::path out(result.out_dir);
  {
    std::ofstream cfg(out / "config.yaml");
    cfg << "# exact configuration of this run (scenario " << s.file << ")\n" << s.config.dump();
  }

  const bool want_video = o.video && outs.video_enabled;
  // The camera renders on its own threads (sim/rendered_camera.h), the video on its own (app/video_recorder.h).
  std::unique_ptr<sim::RenderedCamera> camera;
  if (sim.camera_enabled) {
    camera = std::make_unique<sim::RenderedCamera>(world.model(), cam_id, sim.camera_width, sim.camera_height,
                                                   sim.camera_render_threads, sim.camera_sensor, sim.camera_textures);
  }
  std::unique_ptr<VideoRecorder> video;
  std::string video_error;
  if (want_video) {
    video = std::make_unique<VideoRecorder>(world.model(), outs.video_width, outs.video_height, outs.video_fps,
                                            outs.video_thread);
    video->reserveTimings(static_cast<size_t>(sim.duration_s * outs.video_fps) + 2);
    if (!video->open((out / "video.mp4").string(), &video_error, outs.video_preset)) {
      std::fprintf(stderr, "warning: no video: %s\n", video_error.c_str());
      video.reset();
    }
  }
  const bool video_open = video != nullptr;
  const double view_fovy_deg = world.model()->vis.global.fovy;  // the external view's (sim::Renderer::viewFovyDeg)

  RunLog log((out / "log.csv").string());
  std::ofstream events_file(out / "events.jsonl");
  auto event = [&](double t, const std::string& what, const nlohmann::json& extra = {}) {
    nlohmann::json e = {{"t_s", t}, {"event", what}};
    if (!extra.is_null()) e.update(extra);
    events_file << e.dump() << "\n";
  };
  event(0.0, "start", {{"scenario", s.name}});

  const double dt = world.timestep();
  const long n_ticks = std::lround(sim.duration_s / dt);
  std::vector<double> t_control, t_physics, t_detect;
  t_control.reserve(n_ticks);
  t_physics.reserve(n_ticks);
  const long log_every = std::max(1L, std::lround(1.0 / (outs.log_rate_hz * dt)));
  const double video_period = 1.0 / outs.video_fps;
  double next_video = 0;
  sim::RgbdFrame cam_frame;  // the video inset: the last frame the robot got
  if (camera) camera->reserveTimings(static_cast<size_t>(sim.duration_s * sim.camera_sensor.rate_hz) + 2);
  // The video: a view that frames the robot, the object and the people, the force a person applies as an
  // arrow, a caption (time, phase), and a contact sheet of snapshots at the run's events.
  ViewFramer framer(1.0);
  SnapshotPicker picker({sim.duration_s, 12, 6, 0.5});
  sim::ViewMarkers markers;
  const char* last_phase = "";

  RunMetrics metrics(s);
  ExperimentMetricsParams emp;
  emp.max_recenter_time_s = s.success.max_recenter_time_s;
  ExperimentMetrics experiments(emp);
  sim::People* people = world.people();
  Eigen::Vector3d push_attach = Eigen::Vector3d::Zero();
  bool fell = false;
  std::string fall_reason;
  long saturated = 0;
  Progress progress(s.name, sim.duration_s, o.progress);
  const auto wall_start = Clock::now();
  TickRecord rec;

  long tick = 0;
  t_end = 0;  // simulated time reached (a MuJoCo reset would rewind world.time())
  bool mujoco_reset = false;
  int stopped_by = 0;  // the SIGINT/SIGTERM that ended the run (main's StopSignals), 0: none
  // Faults (sim/faults.h): the controllers get an estimate of the state and their command reaches the motors
  // through the actuator faults; both are skipped when off (the nominal run, bit for bit). The metrics and the
  // log keep the truth: with an estimate, a second model follows the true state for the record.
  ClosedLoop loop(sim.faults, world, model, robot);
  std::unique_ptr<RobotModel> truth_model;
  if (loop.estimated()) truth_model = std::make_unique<RobotModel>(model.path());
  EstimateError estimate_error;
  for (; tick < n_ticks; ++tick) {
    const sim::Measurements& meas = loop.measure();
    const RobotState& st = meas.state;  // the truth
    const double t = st.time_s;
    if (loop.estimated()) estimate_error.add(st, loop.estimate());

    // The robot's computer: state estimate => perception (frames arrive after the camera's latency) =>
    // behaviour => whole-body controller.
    const sim::CameraFrame* frame = camera ? camera->deliver(t) : nullptr;
    if (frame && video_open) {
      cam_frame.width = frame->image.width;
      cam_frame.height = frame->image.height;
      cam_frame.rgb.assign(frame->image.rgb.begin(), frame->image.rgb.end());
    }
    const auto c0 = Clock::now();
    saturated += loop.control(frame);
    const auto c1 = Clock::now();
    (frame ? t_detect : t_control).push_back(elapsedUs(c0, c1) * (frame ? 1e-3 : 1.0));

    // The record of the tick, for the metrics and the log.
    rec.t_s = t;
    rec.dt_s = dt;
    rec.state = st;
    rec.foot_force = meas.foot_force;
    rec.applied = world.appliedCommand();
    if (truth_model) truth_model->update(st);
    deriveFromModel(truth_model ? *truth_model : model, rec);
    for (int i = 0; i < 3; ++i) rec.object_truth_world[i] = world.data()->xpos[3 * bottle + i];
    if (people) recordPeople(*people, t, rec.people, push_attach);
    robot.record(rec);
    metrics.onTick(rec);
    experiments.onTick(rec);
    if (rec.perception.new_frame) {
      metrics.onFrame(rec);
      experiments.onFrame(rec);
    }
    if (people) {  // what the people did during the last step
      for (int k = 0; k < people->numEvents(); ++k) {
        const sim::PeopleEvent& e = people->event(k);
        event(e.t_s, sim::eventName(e.what), {{"person", people->script(e.person).name}});
        picker.mark(e.t_s, sim::eventName(e.what));
      }
      people->clearEvents();
    }
    for (int i = 0; i < events.size(); ++i) {
      const Event& e = events[i];
      if (e.node[0]) event(e.t_s, e.what, {{"node", e.node}, {"from", e.from}, {"to", e.to}});
      else if (e.detail[0]) event(e.t_s, e.what, {{"detail", e.detail}});
      else event(e.t_s, e.what);
    }
    events.clear();

    const double tilt = metrics.tilt();
    if (const char* why = sim.fallReason(st.base_pos, tilt)) {
      fell = true;
      fall_reason = why;
      event(t, "fall", {{"reason", fall_reason}});
      break;
    }

    if (tick % log_every == 0) log.row(rec);

    // The camera renders only at its own rate (the frame reaches perception after the latency); the video
    // at its own.
    if (camera && camera->due(t)) {
      camera->capture(world.data(), t, model.cameraPosition(), model.cameraRotation(), model.basePosition(),
                     model.baseRotation());
    }
    if (rec.phase != last_phase) {  // snapshots at the phases' starts and at the people's events
      if (rec.phase[0]) picker.mark(t, rec.phase);
      last_phase = rec.phase;
    }
    if (video_open && t + 1e-9 >= next_video) {
      const PeopleRecord& pr = rec.people;
      const sim::FreeView& view =
          framer.update(t, framedView(s, view_fovy_deg, st.base_pos, rec.object_truth_world, pr));
      markers.clear();
      if (pr.push_on) addForceArrow(markers, pr.push_point, pr.push_force);
      char caption[160], push[40] = "";
      if (pr.push_on) std::snprintf(push, sizeof(push), "   person's push %.1f N", pr.push_force.norm());
      std::snprintf(caption, sizeof(caption), "t = %5.1f s   %s%s%s", t, rec.phase[0] ? rec.phase : s.name.c_str(),
                    push, pr.object_in_flight ? "   bottle in flight" : "");
      VideoFrameInput in;
      in.t_s = t;
      in.view = &view;
      in.markers = &markers;
      in.inset = &cam_frame;
      if (rec.perception.everSeen() && rec.perception.det.valid) in.detection = &rec.perception.det;
      in.caption = caption;
      if (picker.due(t)) {
        in.snapshot_label = picker.label(rec.phase);
        picker.taken(t);
      }
      video->submit(world.data(), in);
      next_video += video_period;
    }

    const auto p0 = Clock::now();
    world.step();
    t_physics.push_back(elapsedUs(p0, Clock::now()));
    if (world.stateWasReset()) {  // MuJoCo found NaN/Inf/huge values and reset the state: the run is void
      mujoco_reset = true;
      fall_reason = "MuJoCo reset the state (" + world.warnings().text + ")";
      event(t, "mujoco_reset", {{"warnings", world.warnings().text}});
      t_end = t;
      ++tick;
      break;
    }
    t_end = world.time();
    progress.update(t_end, rec.phase);
    if (robot.behaviour().finished()) {  // a behaviour tree that ended ends the run
      ++tick;
      break;
    }
    if (stopSignal() != 0) {  // SIGINT/SIGTERM: the run ends with this tick, the folder is written as always
      stopped_by = stopSignal();
      ++tick;
      break;
    }
  }
  progress.done();
  if (stopped_by) {
    std::fprintf(stderr, "sag: %s: stopped at t = %.3f s simulated, writing %s\n", signalName(stopped_by), t_end,
                 result.out_dir.c_str());
    event(t_end, "interrupted", {{"signal", signalName(stopped_by)}});
  }
  const double wall = elapsedUs(wall_start, Clock::now()) * 1e-6;
  const bool video_ok = video_open ? video->close() : false;
  if (video_open && !video->error().empty()) {
    video_error = video->error();
    std::fprintf(stderr, "warning: video: %s\n", video_error.c_str());
  }
  {
    std::error_code ec;  // ffmpeg's log is kept only when it says something
    if (video_open && fs::exists(video->logPath(), ec) && fs::file_size(video->logPath(), ec) == 0) {
      fs::remove(video->logPath(), ec);
    }
  }

  const sim::WarningReport warn = world.warnings();
  const Eigen::Vector3d p_end = world.measure().state.base_pos;
  const bool finished = robot.behaviour().finished();
  const bool completed = !fell && !mujoco_reset && !stopped_by && (tick == n_ticks || finished);
  const control::Supervisor& sup = robot.wbc().supervisor();
  const bool damping = sup.tripped();
  if (damping && fall_reason.empty()) fall_reason = std::string(control::toString(sup.reason()));

  nlohmann::json m, checks = nlohmann::json::object();
  std::string j_people_outcome;
  metrics.finish(p_end, t_end, fell, m, checks);
  experiments.finish(t_end, checks.contains("recentred"), m, checks);
  m["max_base_tilt_deg"] = m["max_tilt_deg"];
  if (people) {
    const sim::PeopleCounters& pc = people->counters();
    nlohmann::json th = nlohmann::json::array();
    static const char* kOutcome[] = {"pending", "skipped", "in flight", "caught", "dropped", "missed"};
    for (int k = 0; k < people->numThrows(); ++k) {
      const sim::ThrowRecord& r = people->throwRecord(k);
      th.push_back({{"from", people->script(r.from).name}, {"to", people->script(r.to).name},
                    {"release_s", r.t_release}, {"flight_s", r.flight_s},
                    {"outcome", kOutcome[static_cast<int>(r.outcome)]}});
    }
    // What happened to the bottle, in words, for the summary.
    std::string story;
    for (int k = 0; k < people->numThrows(); ++k) {
      const sim::ThrowRecord& r = people->throwRecord(k);
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%s%s threw the bottle to %s at %.2f s (%.2f s flight): %s", story.empty() ? "" : "; ",
                    people->script(r.from).name.c_str(), people->script(r.to).name.c_str(), r.t_release, r.flight_s,
                    r.outcome == sim::ThrowRecord::Outcome::kCaught    ? "caught"
                    : r.outcome == sim::ThrowRecord::Outcome::kDropped ? "dropped on the floor"
                    : r.outcome == sim::ThrowRecord::Outcome::kMissed  ? "missed, it lies somewhere else"
                    : r.outcome == sim::ThrowRecord::Outcome::kSkipped ? "skipped (the thrower did not hold it)"
                                                                       : "not over at the end");
      story += buf;
    }
    if (pc.handovers > 0) story += std::string(story.empty() ? "" : "; ") + "handed over into the gripper";
    if (checks.contains("grasped")) {
      story += std::string(story.empty() ? "" : "; ") +
               (checks["grasped"].get<bool>() ? "the robot holds the bottle" : "the robot does not hold the bottle");
    }
    j_people_outcome = story;
    m["people"] = {{"throws", pc.throws}, {"catches", pc.catches}, {"drops", pc.drops}, {"misses", pc.misses},
                   {"skipped_throws", pc.skipped}, {"handovers", pc.handovers}, {"throw_log", th}};
  }
  if (checks.contains("behaviour")) checks["behaviour"] = robot.behaviour().succeeded();
  m["torque_saturations"] = saturated;
  if (rec.wbc.has_qp) m["command_clamped_ticks"] = rec.wbc.clamped_commands;
  m["supervisor"] = std::string(control::toString(sup.reason()));
  // The monitors (control/supervisor.h): each one's counts; one configured to fail the run adds its check.
  nlohmann::json mon = nlohmann::json::object();
  long violation_ticks = 0;
  for (int i = 0; i < control::kNumMonitors; ++i) {
    const auto id = static_cast<control::Monitor>(i);
    const control::MonitorStats& ms = sup.stats(id);
    const control::MonitorParams& mp = sup.params(id);
    const std::string name(control::toString(id));
    nlohmann::json e = {{"enabled", mp.enabled}, {"fail", mp.fail}, {"ticks", ms.ticks}, {"episodes", ms.episodes},
                        {"acted_ticks", ms.acted}};
    if (!control::unitOf(id).empty()) {
      e["limit"] = mp.limit;
      e["unit"] = std::string(control::unitOf(id));
    }
    if (ms.ticks > 0) {
      e["first_s"] = ms.first_s;
      if (!control::unitOf(id).empty()) e["worst_excess"] = ms.worst;
      if (ms.worst_index >= 0) {
        e["worst_at"] = std::string(id == control::Monitor::FootForce ? kLegNames[ms.worst_index]
                                                                         : kJointNames[ms.worst_index]);
      }
    }
    mon[name] = e;
    violation_ticks += mp.enabled ? ms.ticks : 0;
    if (mp.enabled && mp.fail) checks["monitor_" + name] = ms.ticks == 0;
  }
  m["monitor_violation_ticks"] = violation_ticks;
  const long qp_failed = sup.stats(control::Monitor::QpInfeasible).ticks + sup.stats(control::Monitor::QpIterations).ticks;
  if (rec.wbc.has_qp) m["qp_failed_ticks"] = qp_failed;
  if (events.overflowed() > 0) m["events_dropped"] = events.overflowed();
  bool all_checks = true;
  for (const auto& [k, v] : checks.items()) all_checks &= v.get<bool>();
  const bool success = completed && !damping && warn.total == 0 && all_checks;
  event(t_end, "end", {{"success", success}});

  const Criteria& crit = s.success;
  nlohmann::json j;
  j["scenario"] = s.name;
  j["scenario_file"] = s.file;
  j["description"] = s.description;
  j["seed"] = sim.seed;
  j["sim_time_s"] = t_end;
  j["wall_time_s"] = wall;
  j["real_time_factor"] = wall > 0 ? t_end / wall : 0.0;
  j["completed"] = completed;
  j["interrupted"] = stopped_by != 0;
  if (stopped_by) j["signal"] = signalName(stopped_by);
  j["success"] = success;
  j["fell"] = fell;
  j["fall_reason"] = fall_reason;
  j["mujoco_reset"] = mujoco_reset;
  j["faults"] = faultsSummary(sim);
  if (loop.estimated()) j["faults"]["state"]["estimate_rms"] = estimate_error.json();
  if (!sim.faults.kicks.empty()) {  // the impulse each kick gave: the world's robot mass x dv
    for (size_t k = 0; k < sim.faults.kicks.size(); ++k) {
      j["faults"]["world"]["kicks"][k]["impulse_ns"] = world.robotMass() * sim.faults.kicks[k].delta_v_mps.norm();
    }
  }
  if (s.behaviour.kind == BehaviourSetup::Kind::Tree) {
    const auto& tb = static_cast<const behavior::TreeBehaviour&>(robot.behaviour());
    const behavior::SagStats& st = tb.stats();
    auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    j["behaviour"] = {{"tree", s.behaviour.tree.file},
                      {"result", finished ? (tb.succeeded() ? "SUCCESS" : "FAILURE") : "RUNNING at the end"},
                      {"failure", tb.failure()}};
    m["time_to_detect_s"] = num(st.time_to_detect_s);
    m["time_to_grasp_s"] = num(st.time_to_grasp_s);
    m["object_losses"] = st.object_losses;
    m["grasp_attempts"] = st.grasp_attempts;
    m["search_turns"] = st.search_turns;
    if (!success && fall_reason.empty()) fall_reason = tb.failure();
  }
  if (people) j["people_outcome"] = j_people_outcome;
  j["supervisor"] = {{"state", damping ? "damping" : "ok"},
                     {"reason", std::string(control::toString(sup.reason()))},
                     {"trip_s", damping ? nlohmann::json(sup.tripTime()) : nlohmann::json(nullptr)},
                     {"monitors", mon}};
  if (qp_failed > 0) {
    j["supervisor"]["qp_note"] = "the trunk QP failed in " + std::to_string(qp_failed) +
                                 " ticks (infeasible or iteration cap): its best effort was applied";
  }
  j["mujoco_warnings"] = warn.total;
  j["mujoco_warnings_detail"] = warn.text;
  j["metrics"] = m;
  j["checks"] = checks;
  j["criteria"] = {{"max_base_height_error_m", crit.max_base_height_error_m}, {"max_tilt_deg", crit.max_tilt_deg},
                   {"max_drift_m", crit.max_drift_m}, {"speed_tolerance_rel", crit.speed_tolerance_rel},
                   {"heading_tolerance_deg", crit.heading_tolerance_deg},
                   {"stiffness_tolerance_rel", crit.stiffness_tolerance_rel},
                   {"max_wrist_error_mm", crit.max_wrist_error_mm}, {"no_mujoco_warnings", true},
                   {"no_fall", true}};
  j["timing"] = {{"control_tick_us", stats(t_control, "us")},
                 {"physics_step_us", stats(t_physics, "us")},
                 {"camera_render_ms", stats(camera ? camera->renderMs() : std::vector<double>{}, "ms")},
                 {"detection_ms", stats(t_detect, "ms")},
                 // "egl" (surfaceless, Mesa's software rasteriser), "egl-gpu" (an EGL GPU device) or "osmesa".
                 {"render_backend", camera ? std::string(camera->backend()) + (camera->gpu() ? "-gpu" : "")
                                    : video_open ? video->backend()
                                                 : std::string("none")},
                 {"render_device", camera ? camera->device() : video_open ? video->device() : std::string()},
                 {"render_threads", camera ? camera->threads() : 0},
                 {"camera_wait_s", camera ? camera->waitedS() : 0.0},
                 // The video (app/video_recorder.h): on its own thread unless video.render_thread is false.
                 {"video_thread", video_open && video->threaded()},
                 {"video_frame_ms", stats(video_open ? video->frameMs() : std::vector<double>{}, "ms")},
                 {"video_wait_s", video_open ? video->waitedS() : 0.0}};
  // Issue 12's measure of the loop's overhead: 1 when the run costs no more than rendering its camera frames
  // one after the other (real-time factor x frames per simulated second x median render time).
  if (camera && !camera->renderMs().empty()) {
    j["render_bound_efficiency"] = j["real_time_factor"].get<double>() * sim.camera_sensor.rate_hz *
                                   j["timing"]["camera_render_ms"]["median"].get<double>() * 1e-3;
  }
  j["video"] = video_ok ? "video.mp4" : (want_video ? "failed: " + video_error : "disabled");
  log.close();
  std::string plot_error;
  PlotOptions po;
  po.with_vision = m.contains("feature_err_initial");
  po.with_tree = s.behaviour.kind == BehaviourSetup::Kind::Tree;
  po.with_people = !s.sim.people.empty();
  po.with_push = m.contains("pushes");
  const std::vector<std::string> plots =
      o.plots ? writePlots(out.string(), po, &plot_error) : std::vector<std::string>{};
  if (video_open && video->sheet().size() > 0) {
    std::string sheet_error;
    if (video->sheet().write((out / "contact_sheet.png").string(), 4, &sheet_error)) j["contact_sheet"] = "contact_sheet.png";
    else std::fprintf(stderr, "warning: no contact sheet: %s\n", sheet_error.c_str());
  }
  j["plots"] = plots;
  if (!plot_error.empty()) std::fprintf(stderr, "warning: no plots: %s\n", plot_error.c_str());
  // The camera's frames: captured = delivered + dropped + overwritten + in flight at the end; what the robot saw
  // of them (processed; missing: frame periods without a frame, vision/frame_timing.h).
  const vision::PerceptionOut& perc = robot.perception().out();
  auto frames = [&](long (sim::CameraSensor::*count)() const) { return camera ? (camera->sensor().*count)() : 0L; };
  j["camera_frames"] = {{"captured", frames(&sim::CameraSensor::captured)},
                        {"delivered", frames(&sim::CameraSensor::delivered)},
                        {"dropped", frames(&sim::CameraSensor::dropped)},
                        {"overwritten", frames(&sim::CameraSensor::overwritten)},
                        {"in_flight", frames(&sim::CameraSensor::inFlight)},
                        {"processed", perc.frames},
                        {"missing", perc.frames_missing_total},  {"late_gaps", perc.late_gaps},
                        {"max_gap_s", perc.max_gap_s},           {"servo_decays", rec.wbc.servo_decays}};
  if (rec.perception.everSeen()) {
    // Evaluation only (the controllers never see it): the estimate is the visible front surface's centre,
    // so about one bottle radius (0.033 m) short of the body's axis along the view.
    const int b = world.bodyId("bottle");
    const Eigen::Vector3d truth(world.data()->xpos[3 * b], world.data()->xpos[3 * b + 1], world.data()->xpos[3 * b + 2]);
    j["metrics"]["object_position_error_m"] = (rec.perception.object_world - truth).norm();
  }
  writeSummary(out, j);
  result.success = success;
  result.signal = stopped_by;
  result.summary = j;
  return result;
}

}  // namespace

RunResult runScenario(const Scenario& s, const RunOptions& o) {
  // One OpenCV thread: the segmentation then makes one small allocation per frame (cv::connectedComponents'
  // table) instead of a load-dependent number, and leaves the second core to the simulation.
  cv::setNumThreads(1);
  // Everything that can fail on bad input happens before the run folder exists.
  sim::World world(s.sim.scene_path);
  setUpWorld(s, world);
  RobotModel model(robotModelPath());
  RobotStages robot(s, model);  // perception, behaviour, whole-body controller

  RunResult result;
  result.out_dir = o.out_dir.empty() ? defaultOutDir(s.name) : o.out_dir;
  const std::string out_dir = result.out_dir;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("--out " + out_dir + ": cannot create the run folder: " + ec.message());
  double t_end = 0;
  const auto wall_start = Clock::now();
  try {
    return runInFolder(s, o, world, model, robot, std::move(result), t_end);
  } catch (const std::exception& e) {
    // An exception inside the run (the objects of runInFolder are gone: the log flushed, ffmpeg waited for): the
    // folder still says what happened. The caller maps the exception to the exit code (exitCodeFor).
    nlohmann::json j;
    j["scenario"] = s.name;
    j["scenario_file"] = s.file;
    j["seed"] = s.sim.seed;
    j["sim_time_s"] = t_end;
    j["wall_time_s"] = elapsedUs(wall_start, Clock::now()) * 1e-6;
    j["completed"] = false;
    j["interrupted"] = false;
    j["success"] = false;
    j["faults"] = faultsSummary(s.sim);
    j["error"] = e.what();
    writeSummary(out_dir, j);
    throw;
  }
}

void renderScenario(const Scenario& s, const std::string& out_dir) {
  fs::create_directories(out_dir);
  const SimSetup& sim = s.sim;
  const OutputSetup& outs = s.outputs;
  sim::World world(sim.scene_path);
  setUpWorld(s, world);
  sim::Renderer renderer(world.model(), std::max(sim.camera_width, outs.video_width),
                         std::max(sim.camera_height, outs.video_height));
  const int cam_id = mj_name2id(world.model(), mjOBJ_CAMERA, kCameraName);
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

nlohmann::json robotInfo(const std::string& scene_path) {
  sim::World world(scene_path);
  const mjModel* m = world.model();
  RobotModel model(robotModelPath());
  nlohmann::json j;
  j["scene"] = scene_path;
  j["robot_model"] = robotModelPath();
  j["total_mass_kg"] = model.totalMass();
  j["dofs"] = {{"total", kNumDofs}, {"base", 6}, {"legs", kNumLegJoints}, {"arm", kNumArmJoints},
               {"shelbow", kNumShelbowJoints}, {"wrist", kNumWristJoints}, {"gripper", kNumGripperJoints}};
  j["timestep_s"] = m->opt.timestep;
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& name : kJointNames) {
    const int id = mj_name2id(m, mjOBJ_JOINT, std::string(name).c_str());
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
    const std::string name(kActuatorNames[a]);
    const int id = mj_name2id(m, mjOBJ_ACTUATOR, name.c_str());
    const int trn = m->actuator_trnid[2 * id];
    const bool tendon = m->actuator_trntype[id] == mjTRN_TENDON;
    acts.push_back({{"name", name},
                    {"target", mj_id2name(m, tendon ? mjOBJ_TENDON : mjOBJ_JOINT, trn)},
                    {"target_type", tendon ? "tendon" : "joint"},
                    {"limit", world.actuatorLimit(a)},
                    {"unit", tendon ? "N" : "N m"}});
  }
  j["actuators"] = acts;
  const int cam_id = mj_name2id(m, mjOBJ_CAMERA, kCameraName);
  const vision::CameraIntrinsics K = vision::cameraIntrinsics(m, cam_id, 640, 480);
  j["camera"] = {{"name", kCameraName}, {"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy},
                 {"cx", K.cx}, {"cy", K.cy}, {"fovy_deg", m->cam_fovy[cam_id]}, {"near_m", K.near_m},
                 {"far_m", K.far_m}, {"frame", "optical: z forward, x right, y down"}};
  return j;
}

}  // namespace sag::app
