// Runs a scenario end to end and writes its run folder:
// summary.json, log.csv, events.jsonl, config.yaml (the exact configuration used), video.mp4 and run.mcap.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "app/scenario.h"

namespace sag::app {

struct RunOptions {
  std::string out_dir;  // empty: runs/<scenario>-<timestamp>
  bool video = true;    // --no-video turns it off
  bool plots = true;    // --no-plots turns the PNG plots off (log.csv keeps what they show)
  bool mcap = true;     // --no-mcap: no run.mcap (record.mcap.enabled: false does the same)
  bool progress = true; // on a terminal only
};

struct RunResult {
  bool success = false;
  int signal = 0;  // the SIGINT or SIGTERM that stopped the run at the end of a tick (0: none), see app/interrupt.h
  std::string out_dir;
  nlohmann::json summary;
};

// Throws InputError for bad input, before the run folder exists (or when it cannot be created). An exception inside
// the run is rethrown after summary.json was written with "error" (and what the run reached). When a StopSignals
// is installed (app/interrupt.h) and SIGINT or SIGTERM arrives, the run ends at the end of that tick and writes the
// whole folder (summary.json: "interrupted": true, "signal"); RunResult::signal says which.
RunResult runScenario(const Scenario& scenario, const RunOptions& options);

// Writes scene.png, camera_rgb.png and camera_depth.png (16-bit mm) of the scenario's initial state.
void renderScenario(const Scenario& scenario, const std::string& out_dir);

// The robot as loaded (for `sag info`).
nlohmann::json robotInfo(const RobotDescription& robot, const std::string& arena_path);

}  // namespace sag::app
