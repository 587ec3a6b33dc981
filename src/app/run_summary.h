// RunSummary: what a run's summary.json holds, as a struct with its JSON conversion both ways. The runner fills
// and writes it; `sag campaign` and the tests read it back. metrics and faults stay JSON objects: each
// experiment (app/metrics.cpp, app/experiment_metrics.cpp) and each fault (app/scenario_faults.cpp) words its own.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sag::app {

// The distribution of one per-tick or per-frame timing.
struct StatsSummary {
  std::string unit;
  long samples = 0;
  std::optional<double> median, p99, max;
  // Median, 99th percentile and maximum of v (sorted in place).
  static StatsSummary of(std::vector<double> v, const char* unit);
};

// One supervisor monitor over the run (robot/control/supervisor.h).
struct MonitorSummary {
  bool enabled = true, fail = false;
  long ticks = 0, episodes = 0, acted_ticks = 0;
  std::optional<double> limit;     // with its unit, for monitors that have one
  std::string unit;
  std::optional<double> first_s, worst_excess;  // when it saw a violation
  std::string worst_at;            // the joint or leg of the worst value
};

struct RunSummary {
  std::string scenario, scenario_file, description;
  unsigned seed = 0;
  double sim_time_s = 0, wall_time_s = 0, real_time_factor = 0;
  bool completed = false, interrupted = false;
  std::string signal;  // the SIGINT/SIGTERM that stopped it (interrupted)
  bool success = false, fell = false, mujoco_reset = false;
  std::string fall_reason;
  nlohmann::json faults = nlohmann::json::object();
  // The robot's estimate against the truth (app/estimation_metrics.h): source, position, yaw, velocity,
  // attitude and contact errors.
  nlohmann::json estimation = nlohmann::json::object();
  // The robot against furniture, obstacles, people and clutter (app/contact_metrics.h), and the generated room
  // (scene.generate: its name, category, variant, target, support, light; empty otherwise).
  nlohmann::json contacts = nlohmann::json::object();
  nlohmann::json scene = nlohmann::json::object();
  struct Behaviour {
    std::string tree, result, failure;
  };
  std::optional<Behaviour> behaviour;  // a behaviour tree ran
  std::optional<std::string> people_outcome;
  struct Supervisor {
    std::string state = "ok", reason = "none";
    std::optional<double> trip_s;
    std::map<std::string, MonitorSummary> monitors;
    std::string qp_note;
  } supervisor;
  long mujoco_warnings = 0;
  std::string mujoco_warnings_detail;
  nlohmann::json metrics = nlohmann::json::object();
  std::map<std::string, bool> checks;
  nlohmann::json criteria = nlohmann::json::object();
  struct Timing {
    StatsSummary control_tick_us, physics_step_us, camera_render_ms, detection_ms, video_frame_ms;
    std::string render_backend = "none", render_device;
    int render_threads = 0;
    double camera_wait_s = 0, video_wait_s = 0;
    bool video_thread = false;
  } timing;
  std::optional<double> render_bound_efficiency;
  std::string video = "disabled";
  std::optional<std::string> contact_sheet;
  // run.mcap (app/run_mcap.h): "run.mcap", "disabled", "removed" (a campaign keeps only some) or "failed: why".
  struct Mcap {
    std::string file = "disabled";
    std::map<std::string, long> messages;  // per topic
    double size_mb = 0;
    double wait_s = 0;    // the physics thread waited for the recording thread [s]
    double write_s = 0;   // the recording thread's busy time [s]
  } mcap;
  std::optional<std::string> failure_frame;  // failure_frame.png: a failed run's last moment (app/failure_frame.h)
  std::vector<std::string> plots;
  struct CameraFrames {
    long captured = 0, delivered = 0, dropped = 0, overwritten = 0, in_flight = 0;
    long processed = 0, missing = 0, late_gaps = 0, servo_decays = 0;
    double max_gap_s = 0;
  } camera_frames;
  // An exception ended the run: only what it reached is written (scenario, seed, times, faults, error).
  std::optional<std::string> error;
};

void to_json(nlohmann::json& j, const RunSummary& s);
// Missing keys keep their defaults (a summary of an exception has few); a key of the wrong type throws
// nlohmann::json::exception.
void from_json(const nlohmann::json& j, RunSummary& s);

// summary.json whole or not at all (a reader, e.g. a campaign, never sees half of it): a temporary file, renamed.
void writeSummary(const std::string& dir, const RunSummary& s);

}  // namespace sag::app
