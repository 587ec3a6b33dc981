// sag: Search, Approach and Grasp on a simulated torque-controlled quadruped manipulator.
//   sag info [--json]
//   sag run [SCENARIO] [--out DIR] [--duration S] [--seed N] [--set key=value ...] [--no-video] [--no-plots]
//   sag render SCENARIO --out DIR [--seed N] [--set key=value ...]
//   sag view [SCENARIO] [--seed N] [--set key=value ...] [--state-file PATH] [--fps HZ] [--speed F]
//   sag tree FILE | sag tree --nodes
//   sag campaign SCENARIO --trials N [--jobs J] [--seed S] [--randomize KEY=LO:HI ...] [--set ...]
//                [--compare KEY=V1,V2,...] [--shard I/K] [--resume] --out DIR
//   sag campaign-merge DIR1 DIR2 ... --out DIR
// Exit codes (app/interrupt.h, docs/cli.md): 0 the run completed and met its success criteria; 1 it completed (or fell,
// or the supervisor tripped) and failed them; 2 bad input (command line, unknown scenario, malformed YAML, unknown
// key, a value out of its range, a model that fails to load, ...), nothing ran; 3 an internal error (an exception
// during the run: summary.json holds "error"); 130 / 143: stopped by SIGINT / SIGTERM, the folder written.
// campaign and campaign-merge: 0 when the table is written (whatever the trials' outcome), 2 bad input, 130 / 143
// when the campaign was stopped by SIGINT / SIGTERM (forwarded to the running trials; campaign.json written).
#include <climits>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/campaign.h"
#include "app/interrupt.h"
#include "app/runner.h"
#include "app/scenario.h"
#include "app/viewer.h"
#include "robot/behavior/tree_behaviour.h"
#include "common/config.h"

namespace {

void printInfo(const nlohmann::json& j) {
  std::printf("robot: %s\n", j["robot_model"].get<std::string>().c_str());
  std::printf("total mass: %.3f kg\n", j["total_mass_kg"].get<double>());
  const auto& d = j["dofs"];
  std::printf("DoFs: %d (base 6, legs %d, arm %d = Shelbow %d + wrist %d, gripper %d)\n", d["total"].get<int>(),
              d["legs"].get<int>(), d["arm"].get<int>(), d["shelbow"].get<int>(), d["wrist"].get<int>(),
              d["gripper"].get<int>());
  std::printf("\n%-13s %-7s %-22s %s\n", "joint", "type", "range", "velocity limit");
  for (const auto& jj : j["joints"]) {
    std::string range = jj["range"].is_string()
                            ? jj["range"].get<std::string>()
                            : "[" + std::to_string(jj["range"][0].get<double>()).substr(0, 7) + ", " +
                                  std::to_string(jj["range"][1].get<double>()).substr(0, 7) + "]";
    std::printf("%-13s %-7s %-22s %.3f\n", jj["name"].get<std::string>().c_str(),
                jj["type"].get<std::string>().c_str(), range.c_str(), jj["velocity_limit"].get<double>());
  }
  std::printf("\n%-10s %-15s %s\n", "actuator", "drives", "limit");
  for (const auto& a : j["actuators"]) {
    std::printf("%-10s %-6s %-8s %.0f %s\n", a["name"].get<std::string>().c_str(),
                a["target_type"].get<std::string>().c_str(), a["target"].get<std::string>().c_str(),
                a["limit"].get<double>(), a["unit"].get<std::string>().c_str());
  }
  const auto& c = j["camera"];
  std::printf("\ncamera %s: %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f px (fovy %.2f deg), depth %.3f..%.1f m, %s\n",
              c["name"].get<std::string>().c_str(), c["width"].get<int>(), c["height"].get<int>(),
              c["fx"].get<double>(), c["fy"].get<double>(), c["cx"].get<double>(), c["cy"].get<double>(),
              c["fovy_deg"].get<double>(), c["near_m"].get<double>(), c["far_m"].get<double>(),
              c["frame"].get<std::string>().c_str());
}

// --seed N: the scenario's seed, checked here so that the message names the flag (not the --set it becomes).
std::string seedSet(long long seed) {
  if (seed < 0 || seed > INT_MAX) {
    throw sag::InputError("--seed: expected an integer in 0.." + std::to_string(INT_MAX) + ", got " +
                          std::to_string(seed));
  }
  return "scenario.seed=" + std::to_string(seed);
}

// --duration S: a number of seconds in (0, 1 day], the range of scenario.duration_s.
std::string durationSet(double s) {
  if (!(s > 0 && s <= 86400)) {
    throw sag::InputError("--duration: expected a number of seconds in (0, 86400], got " + sag::numberText(s));
  }
  return "scenario.duration_s=" + sag::numberText(s);
}

void printCampaign(const nlohmann::ordered_json& c, const std::string& out) {
  if (c.contains("resumed_trials")) {  // --resume: how many were kept, so that "none" is never a surprise
    std::printf("%s: %d trial(s) kept from an earlier run of this campaign (trial.json), the others run now\n",
                out.c_str(), c["resumed_trials"].get<int>());
  }
  if (c.contains("compare")) {  // one line per configuration
    std::printf("%s: %d trials x %zu configurations of %s, %.1f s, parallel efficiency %.2f -> %s/campaign.json, "
                "campaign.md\n",
                c["scenario"].get<std::string>().c_str(), c["n_trials"].get<int>(), c["configurations"].size(),
                c["compare"]["key"].get<std::string>().c_str(), c["total_wall_time_s"].get<double>(),
                c["parallel_efficiency"].get<double>(), out.c_str());
    for (const auto& b : c["configurations"]) {
      const auto& ci = b["success_rate_ci95"];
      std::printf("  %s: %d trials, %d succeeded (95%% interval %.0f-%.0f%%), %zu failure reason(s)\n",
                  b["set"].get<std::string>().c_str(), b["completed_trials"].get<int>(), b["successes"].get<int>(),
                  100 * ci[0].get<double>(), 100 * ci[1].get<double>(), b["failure_reasons"].size());
    }
    return;
  }
  const auto& ci = c["success_rate_ci95"];
  std::printf("%s: %d trials, %d succeeded (95%% interval %.0f-%.0f%%), %zu failure reason(s), %.1f s, parallel "
              "efficiency %.2f -> %s/campaign.json, campaign.md\n",
              c["scenario"].get<std::string>().c_str(), c["completed_trials"].get<int>(), c["successes"].get<int>(),
              100 * ci[0].get<double>(), 100 * ci[1].get<double>(), c["failure_reasons"].size(),
              c["total_wall_time_s"].get<double>(), c["parallel_efficiency"].get<double>(), out.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sag: Search, Approach and Grasp with a torque-controlled quadruped manipulator (MuJoCo)"};
  app.require_subcommand(1);

  auto* info = app.add_subcommand("info", "Describe the robot as loaded");
  bool json = false;
  info->add_flag("--json", json, "Print JSON");

  auto* run = app.add_subcommand("run", "Run a scenario and write its run folder");
  std::string scenario = "sag-bottle", out;
  double duration = 0;
  long long seed = 0;
  std::vector<std::string> sets;
  bool no_video = false;
  run->add_option("SCENARIO", scenario, "Scenario name (config/scenarios/) or YAML path")->capture_default_str();
  run->add_option("--out", out, "Run folder (default runs/<scenario>-<timestamp>)");
  run->add_option("--duration", duration, "Simulated time [s]");
  run->add_option("--seed", seed, "Random seed");
  run->add_option("--set", sets, "Override a key: --set key=value (repeatable)");
  run->add_flag("--no-video", no_video, "Do not write video.mp4");
  bool no_plots = false;
  run->add_flag("--no-plots", no_plots, "Do not draw the PNG plots (log.csv holds their data)");

  auto* render = app.add_subcommand("render", "Render the scenario's initial state to PNG files");
  std::string render_scenario, render_out;
  render->add_option("SCENARIO", render_scenario, "Scenario name or YAML path")->required();
  render->add_option("--out", render_out, "Output folder")->required();
  long long render_seed = 0;
  std::vector<std::string> render_sets;
  render->add_option("--seed", render_seed, "Random seed");
  render->add_option("--set", render_sets, "Override a key: --set key=value (repeatable)");

  auto* view = app.add_subcommand("view", "Run a scenario in an interactive window (GLFW), paced to real time");
  std::string view_scenario = "sag-bottle";
  long long view_seed = 0;
  std::vector<std::string> view_sets;
  sag::app::ViewerOptions vo;
  view->add_option("SCENARIO", view_scenario, "Scenario name (config/scenarios/) or YAML path")->capture_default_str();
  view->add_option("--seed", view_seed, "Random seed");
  view->add_option("--set", view_sets, "Override a key: --set key=value (repeatable)");
  view->add_option("--state-file", vo.state_file,
                   "Rewrite this JSON file once a second: sim time, base position and command, supervisor, push");
  view->add_option("--fps", vo.fps, "At most this many window frames per second")->capture_default_str();
  view->add_option("--speed", vo.speed, "Slow-motion factor at start (simulated s per wall s, 1/64..4)")
      ->capture_default_str();
  view->add_option("--width", vo.width, "Window width [px]")->capture_default_str()->check(CLI::Range(320, 8192));
  view->add_option("--height", vo.height, "Window height [px]")->capture_default_str()->check(CLI::Range(240, 8192));

  auto* tree = app.add_subcommand("tree", "Validate a behaviour tree (BT.CPP v4/v3 XML) and print its outline");
  std::string tree_file;
  bool tree_nodes = false;
  tree->add_option("FILE", tree_file, "Tree XML (e.g. config/trees/sag.xml)");
  tree->add_flag("--nodes", tree_nodes, "Print the TreeNodesModel XML of every registered node (for Groot2)");

  auto* campaign = app.add_subcommand("campaign", "Run N seeded trials of a scenario, J at a time, and tabulate them");
  sag::app::CampaignOptions co;
  double c_duration = 0;
  campaign->add_option("SCENARIO", co.scenario, "Scenario name (config/scenarios/) or YAML path")->required();
  campaign->add_option("--trials", co.trials, "Number of trials N (trial i: seed S + i)")->required();
  campaign->add_option("--jobs", co.jobs, "Trials at a time (default: the number of cores)");
  campaign->add_option("--seed", co.seed, "First seed S (default: the scenario's scenario.seed)");
  campaign->add_option("--randomize", co.randomize,
                       "KEY=LO:HI or KEY[i]=LO:HI: drawn uniformly per trial (repeatable)");
  campaign->add_option("--set", co.sets, "Override a key in every trial: --set key=value (repeatable)");
  campaign->add_option("--duration", c_duration, "Simulated time of each trial [s]");
  campaign->add_option("--compare", co.compare,
                       "KEY=V1,V2,...: run the same trials once per value (--set KEY=V), side by side")
      ->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  campaign->add_option("--shard", co.shard, "I/K: run only the trials with index % K == I");
  campaign->add_flag("--resume", co.resume,
                     "Keep the finished trials of an earlier run of this campaign in --out (their trial.json: same "
                     "campaign, trial and executable) and run only the others");
  campaign->add_option("--out", co.out_dir,
                       "Campaign folder (trial-XXXX/ or KEY=V/trial-XXXX/, campaign.json, campaign.md)")
      ->required();

  auto* merge = app.add_subcommand("campaign-merge", "Join the shards of one campaign into one table");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  merge->add_option("DIRS", merge_dirs, "The shards' --out folders")->required();
  merge->add_option("--out", merge_out, "Merged campaign folder")->required();

  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + sag::app::shellQuote(argv[i]);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    if (*info) {
      const auto j = sag::app::robotInfo(sag::sagRoot() + "/models/scene_arena.xml");
      if (json) {
        std::cout << j.dump(2) << "\n";
      } else {
        printInfo(j);
      }
      return 0;
    }
    if (*run) {
      // The flags' values are checked here, so that the message names the flag (not the --set it becomes).
      if (run->count("--duration")) sets.push_back(durationSet(duration));
      if (run->count("--seed")) sets.push_back(seedSet(seed));
      const auto s = sag::app::loadScenario(scenario, sets);
      sag::app::RunOptions opts;
      opts.out_dir = out;
      opts.video = !no_video;
      opts.plots = !no_plots;
      const sag::app::StopSignals stop;  // SIGINT/SIGTERM: the run ends at the end of the tick, the folder written
      const auto r = sag::app::runScenario(s, opts);
      const auto& j = r.summary;
      const std::string outcome = r.signal ? std::string("INTERRUPTED (") + sag::app::signalName(r.signal) + ")"
                                           : r.success ? "SUCCESS" : "FAILED";
      std::printf("%s: %s in %.2f s simulated (%.2fx real time), warnings %d%s -> %s\n", s.name.c_str(),
                  outcome.c_str(), j["sim_time_s"].get<double>(), j["real_time_factor"].get<double>(),
                  j["mujoco_warnings"].get<int>(), j["fell"].get<bool>() ? ", FELL" : "", r.out_dir.c_str());
      std::printf("metrics: %s\n", j["metrics"].dump().c_str());
      if (r.signal) return sag::app::exitCodeForSignal(r.signal);
      return r.success ? sag::app::kExitSuccess : sag::app::kExitFailed;
    }
    if (*view) {
      if (!sag::app::viewerAvailable()) return sag::app::runViewer({}, vo);  // says it was built without GLFW
      if (view->count("--seed")) view_sets.push_back(seedSet(view_seed));
      if (!(vo.fps > 0 && vo.fps <= 240)) throw sag::InputError("--fps: expected a rate in (0, 240] Hz, got " + sag::numberText(vo.fps));
      if (!(vo.speed >= 1.0 / 64 && vo.speed <= 4)) {
        throw sag::InputError("--speed: expected a factor in [1/64, 4], got " + sag::numberText(vo.speed));
      }
      const auto s = sag::app::loadScenario(view_scenario, view_sets);
      const sag::app::StopSignals stop;  // SIGINT/SIGTERM close the window
      return sag::app::runViewer(s, vo);
    }
    if (*tree) {
      sag::behavior::Factory f;
      sag::behavior::registerSagNodesForTools(f);
      if (tree_nodes) {
        std::cout << f.treeNodesModelXml();
        return 0;
      }
      if (tree_file.empty()) throw sag::InputError("sag tree: expected a FILE or --nodes");
      const auto t = f.createTreeFromFile(tree_file);
      std::cout << t.outline();
      std::fprintf(stderr, "%s: valid (%zu nodes)\n", tree_file.c_str(), t.nodes().size());
      return 0;
    }
    if (*campaign) {
      if (campaign->count("--jobs") && co.jobs < 1) {
        throw sag::InputError("--jobs: expected an integer >= 1, got " + std::to_string(co.jobs));
      }
      if (campaign->count("--seed") && co.seed < 0) {
        throw sag::InputError("--seed: expected an integer >= 0, got " + std::to_string(co.seed));
      }
      if (campaign->count("--duration")) co.sets.push_back(durationSet(c_duration));
      if (campaign->count("--compare") && co.compare.empty()) {
        throw sag::InputError("--compare: expected KEY=V1,V2,... (one documented key, at least 2 distinct values)");
      }
      co.command_line = command_line;
      // SIGINT/SIGTERM: forwarded to the running trials, no new one starts, campaign.json written with those so far.
      const sag::app::StopSignals stop;
      const auto c = sag::app::runCampaign(co);
      printCampaign(c, co.out_dir);
      if (const int sig = sag::app::stopSignal()) return sag::app::exitCodeForSignal(sig);
      return 0;
    }
    if (*merge) {
      const auto c = sag::app::mergeCampaigns(merge_dirs, merge_out, command_line);
      printCampaign(c, merge_out);
      return 0;
    }
    if (*render) {
      if (render->count("--seed")) render_sets.push_back(seedSet(render_seed));
      const auto s = sag::app::loadScenario(render_scenario, render_sets);
      sag::app::renderScenario(s, render_out);
      std::printf("wrote %s/scene.png, camera_rgb.png, camera_depth.png\n", render_out.c_str());
      return 0;
    }
  } catch (const std::exception& e) {
    const int code = sag::app::exitCodeFor(e);
    std::fprintf(stderr, "sag: %s: %s\n", code == sag::app::kExitBadInput ? "error" : "internal error", e.what());
    return code;
  }
  return sag::app::kExitBadInput;
}
