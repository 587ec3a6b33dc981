// sag: Search, Approach and Grasp on a simulated torque-controlled quadruped manipulator.
//   sag info [--json]
//   sag run [SCENARIO] [--out DIR] [--duration S] [--seed N] [--set key=value ...] [--no-video] [--no-plots] [--no-mcap]
//   sag render SCENARIO --out DIR [--seed N] [--set key=value ...]
//   sag view [SCENARIO] [--seed N] [--set key=value ...] [--state-file PATH] [--fps HZ] [--speed F]
//   sag tree FILE | sag tree --nodes
//   sag campaign SCENARIO --trials N [--jobs J] [--seed S] [--randomize KEY=LO:HI ...] [--set ...]
//                [--compare KEY=V1,V2,...] [--shard I/K] [--resume] --out DIR
//   sag campaign-merge DIR1 DIR2 ... --out DIR
//   sag benchmark NAME [--jobs J] [--scenes N] [--shard I/K] [--resume] [--set ...] --out DIR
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

#include <algorithm>

#include <CLI/CLI.hpp>

#include "app/benchmark.h"
#include "app/campaign.h"
#include "app/interrupt.h"
#include "app/robot_check.h"
#include "app/runner.h"
#include "app/scenario.h"
#include "app/viewer.h"
#include "robot/behavior/tree_behaviour.h"
#include "common/config.h"

namespace {

// `sag info --keys`: every key of the configuration tables with its unit, what it accepts and its default.
void printKeys() {
  const sag::Config defaults = sag::Config::loadDefaults(sag::sagRoot() + "/config/defaults.yaml");
  std::printf("%-44s %-10s %-40s %s\n", "key", "unit", "accepts", "default");
  auto keys = sag::app::scenarioKeys();
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  for (const sag::KeyInfo& k : keys) {
    YAML::Emitter e;
    e << YAML::Flow << defaults.getNode(k.key);
    std::string value = e.c_str();
    if (value.size() > 40) value = value.substr(0, 37) + "...";
    std::printf("%-44s %-10s %-40s %s\n", k.key.c_str(), k.unit.c_str(), k.expected.c_str(), value.c_str());
  }
}

void printInfo(const nlohmann::json& j) {
  std::printf("robot %s: %s\n", j["robot"]["name"].get<std::string>().c_str(),
              j["robot"]["summary"].get<std::string>().c_str());
  std::printf("model: %s\n", j["robot_model"].get<std::string>().c_str());
  std::printf("total mass: %.3f kg\n", j["total_mass_kg"].get<double>());
  const auto& d = j["dofs"];
  std::printf("DoFs: %d (base 6, legs %d, arm %d = Shelbow %d + wrist %d, gripper %d)\n", d["total"].get<int>(),
              d["legs"].get<int>(), d["arm"].get<int>(), d["shelbow"].get<int>(), d["wrist"].get<int>(),
              d["gripper"].get<int>());
  std::printf("\n%-16s %-7s %-22s %s\n", "joint", "type", "range", "velocity limit");
  for (const auto& jj : j["joints"]) {
    std::string range = jj["range"].is_string()
                            ? jj["range"].get<std::string>()
                            : "[" + std::to_string(jj["range"][0].get<double>()).substr(0, 7) + ", " +
                                  std::to_string(jj["range"][1].get<double>()).substr(0, 7) + "]";
    std::printf("%-16s %-7s %-22s %.3f\n", jj["name"].get<std::string>().c_str(),
                jj["type"].get<std::string>().c_str(), range.c_str(), jj["velocity_limit"].get<double>());
  }
  std::printf("\n%-16s %-24s %s\n", "actuator", "drives", "limit");
  for (const auto& a : j["actuators"]) {
    std::printf("%-16s %-7s %-16s %.0f %s\n", a["name"].get<std::string>().c_str(),
                a["target_type"].get<std::string>().c_str(), a["target"].get<std::string>().c_str(),
                a["limit"].get<double>(), a["unit"].get<std::string>().c_str());
  }
  std::printf("\nchecks (docs/robots.md):\n");
  for (const auto& k : j["checks"]) {
    std::printf("  %-4s %-24s %s\n", k["ok"].get<bool>() ? "ok" : "FAIL", k["name"].get<std::string>().c_str(),
                k["detail"].get<std::string>().c_str());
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

// --robot NAME: the robot (robots/NAME/robot.yaml), checked here so that the message names the flag.
std::string robotSet(const std::string& name) {
  const std::vector<std::string> known = sag::robotNames();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
    throw sag::InputError("--robot: expected a robot of " + sag::sagRoot() + "/robots (" + list + "), got '" + name + "'");
  }
  return "robot.name=" + name;
}
CLI::Option* addRobotOption(CLI::App* app, std::string& robot) {
  return app->add_option("--robot", robot, "The robot (a folder of robots/, e.g. " + std::string(sag::kDefaultRobot) +
                                               "; default: the scenario's robot.name)");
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

// ---- the subcommands: each adds its options, then runs with them ------------------------------------------

struct RunCommand {
  CLI::App* app = nullptr;
  std::string scenario = "sag-bottle", out;
  double duration = 0;
  long long seed = 0;
  std::vector<std::string> sets;
  std::string robot;
  bool no_video = false, no_plots = false, no_mcap = false;
  void add(CLI::App& root) {
    app = root.add_subcommand("run", "Run a scenario and write its run folder");
    addRobotOption(app, robot);
    app->add_option("SCENARIO", scenario, "Scenario name (config/scenarios/) or YAML path")->capture_default_str();
    app->add_option("--out", out, "Run folder (default runs/<scenario>-<timestamp>)");
    app->add_option("--duration", duration, "Simulated time [s]");
    app->add_option("--seed", seed, "Random seed");
    app->add_option("--set", sets, "Override a key: --set key=value (repeatable)");
    app->add_flag("--no-video", no_video, "Do not write video.mp4");
    app->add_flag("--no-plots", no_plots, "Do not draw the PNG plots (log.csv holds their data)");
    app->add_flag("--no-mcap", no_mcap, "Do not write run.mcap (docs/foxglove.md)");
  }
  int exec() {
    // The flags' values are checked here, so that the message names the flag (not the --set it becomes).
    if (app->count("--duration")) sets.push_back(durationSet(duration));
    if (app->count("--seed")) sets.push_back(seedSet(seed));
    if (app->count("--robot")) sets.push_back(robotSet(robot));
    const auto s = sag::app::loadScenario(scenario, sets);
    sag::app::RunOptions opts;
    opts.out_dir = out;
    opts.video = !no_video;
    opts.plots = !no_plots;
    opts.mcap = !no_mcap;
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
};

struct RenderCommand {
  CLI::App* app = nullptr;
  std::string scenario, out;
  long long seed = 0;
  std::vector<std::string> sets;
  std::string robot;
  void add(CLI::App& root) {
    app = root.add_subcommand("render", "Render the scenario's initial state to PNG files");
    addRobotOption(app, robot);
    app->add_option("SCENARIO", scenario, "Scenario name or YAML path")->required();
    app->add_option("--out", out, "Output folder")->required();
    app->add_option("--seed", seed, "Random seed");
    app->add_option("--set", sets, "Override a key: --set key=value (repeatable)");
  }
  int exec() {
    if (app->count("--seed")) sets.push_back(seedSet(seed));
    if (app->count("--robot")) sets.push_back(robotSet(robot));
    const auto s = sag::app::loadScenario(scenario, sets);
    sag::app::renderScenario(s, out);
    std::printf("wrote %s/scene.png, camera_rgb.png, camera_depth.png\n", out.c_str());
    return 0;
  }
};

struct ViewCommand {
  CLI::App* app = nullptr;
  std::string scenario = "sag-bottle";
  long long seed = 0;
  std::vector<std::string> sets;
  std::string robot;
  sag::app::ViewerOptions vo;
  void add(CLI::App& root) {
    app = root.add_subcommand("view", "Run a scenario in an interactive window (GLFW), paced to real time");
    addRobotOption(app, robot);
    app->add_option("SCENARIO", scenario, "Scenario name (config/scenarios/) or YAML path")->capture_default_str();
    app->add_option("--seed", seed, "Random seed");
    app->add_option("--set", sets, "Override a key: --set key=value (repeatable)");
    app->add_option("--state-file", vo.state_file,
                    "Rewrite this JSON file once a second: sim time, base position and command, supervisor, push");
    app->add_option("--fps", vo.fps, "At most this many window frames per second")->capture_default_str();
    app->add_option("--speed", vo.speed, "Slow-motion factor at start (simulated s per wall s, 1/64..4)")
        ->capture_default_str();
    app->add_option("--width", vo.width, "Window width [px]")->capture_default_str()->check(CLI::Range(320, 8192));
    app->add_option("--height", vo.height, "Window height [px]")->capture_default_str()->check(CLI::Range(240, 8192));
  }
  int exec() {
    if (!sag::app::viewerAvailable()) return sag::app::runViewer({}, vo);  // says it was built without GLFW
    if (app->count("--seed")) sets.push_back(seedSet(seed));
    if (!(vo.fps > 0 && vo.fps <= 240)) throw sag::InputError("--fps: expected a rate in (0, 240] Hz, got " + sag::numberText(vo.fps));
    if (!(vo.speed >= 1.0 / 64 && vo.speed <= 4)) {
      throw sag::InputError("--speed: expected a factor in [1/64, 4], got " + sag::numberText(vo.speed));
    }
    if (app->count("--robot")) sets.push_back(robotSet(robot));
    const auto s = sag::app::loadScenario(scenario, sets);
    const sag::app::StopSignals stop;  // SIGINT/SIGTERM close the window
    return sag::app::runViewer(s, vo);
  }
};

struct TreeCommand {
  CLI::App* app = nullptr;
  std::string file;
  bool nodes = false;
  void add(CLI::App& root) {
    app = root.add_subcommand("tree", "Validate a behaviour tree (BT.CPP v4/v3 XML) and print its outline");
    app->add_option("FILE", file, "Tree XML (e.g. config/trees/sag.xml)");
    app->add_flag("--nodes", nodes, "Print the TreeNodesModel XML of every registered node (for Groot2)");
  }
  int exec() {
    sag::behavior::Factory f;
    sag::behavior::registerSagNodesForTools(f);
    if (nodes) {
      std::cout << f.treeNodesModelXml();
      return 0;
    }
    if (file.empty()) throw sag::InputError("sag tree: expected a FILE or --nodes");
    const auto t = f.createTreeFromFile(file);
    std::cout << t.outline();
    std::fprintf(stderr, "%s: valid (%zu nodes)\n", file.c_str(), t.nodes().size());
    return 0;
  }
};

struct CampaignCommand {
  CLI::App* app = nullptr;
  sag::app::CampaignOptions co;
  double duration = 0;
  std::string robot;
  void add(CLI::App& root) {
    app = root.add_subcommand("campaign", "Run N seeded trials of a scenario, J at a time, and tabulate them");
    addRobotOption(app, robot);
    app->add_option("SCENARIO", co.scenario, "Scenario name (config/scenarios/) or YAML path")->required();
    app->add_option("--trials", co.trials, "Number of trials N (trial i: seed S + i)")->required();
    app->add_option("--jobs", co.jobs, "Trials at a time (default: the number of cores)");
    app->add_option("--seed", co.seed, "First seed S (default: the scenario's scenario.seed)");
    app->add_option("--randomize", co.randomize, "KEY=LO:HI or KEY[i]=LO:HI: drawn uniformly per trial (repeatable)");
    app->add_option("--set", co.sets, "Override a key in every trial: --set key=value (repeatable)");
    app->add_option("--duration", duration, "Simulated time of each trial [s]");
    app->add_option("--compare", co.compare, "KEY=V1,V2,...: run the same trials once per value (--set KEY=V), side by side")
        ->multi_option_policy(CLI::MultiOptionPolicy::Throw);
    app->add_option("--shard", co.shard, "I/K: run only the trials with index % K == I");
    app->add_flag("--resume", co.resume,
                  "Keep the finished trials of an earlier run of this campaign in --out (their trial.json: same "
                  "campaign, trial and executable) and run only the others");
    app->add_option("--keep-mcap", co.keep_mcap, "The trials' run.mcap: all, failed (the default) or none")
        ->check(CLI::IsMember({"all", "failed", "none"}));
    app->add_option("--out", co.out_dir, "Campaign folder (trial-XXXX/ or KEY=V/trial-XXXX/, campaign.json, campaign.md)")
        ->required();
  }
  int exec(const std::string& command_line) {
    if (app->count("--jobs") && co.jobs < 1) {
      throw sag::InputError("--jobs: expected an integer >= 1, got " + std::to_string(co.jobs));
    }
    if (app->count("--seed") && co.seed < 0) {
      throw sag::InputError("--seed: expected an integer >= 0, got " + std::to_string(co.seed));
    }
    if (app->count("--duration")) co.sets.push_back(durationSet(duration));
    if (app->count("--robot")) co.sets.push_back(robotSet(robot));
    if (app->count("--compare") && co.compare.empty()) {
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
};

struct BenchmarkCommand {
  CLI::App* app = nullptr;
  sag::app::BenchmarkOptions bo;
  std::string robot;
  void add(CLI::App& root) {
    app = root.add_subcommand("benchmark", "Run a benchmark's scenes (config/benchmarks/), one campaign per "
                                           "category, and report per category and overall");
    app->add_option("BENCHMARK", bo.benchmark, "Benchmark name (config/benchmarks/) or YAML path")->required();
    addRobotOption(app, robot);
    app->add_option("--jobs", bo.jobs, "Scenes at a time (default: the number of cores)");
    app->add_option("--scenes", bo.scenes, "Only the first N scenes of each category (a short version)");
    app->add_option("--set", bo.sets, "Override a key in every scene: --set key=value (repeatable)");
    app->add_option("--shard", bo.shard, "I/K: run only the scenes with index % K == I of each category");
    app->add_flag("--resume", bo.resume, "Keep the finished scenes of an earlier run in --out, run the others");
    app->add_option("--keep-mcap", bo.keep_mcap, "The scenes' run.mcap: all, failed (the default) or none")
        ->check(CLI::IsMember({"all", "failed", "none"}));
    app->add_option("--out", bo.out_dir, "Benchmark folder (<category>/, benchmark.json, benchmark.md, failures.png)")
        ->required();
  }
  int exec(const std::string& command_line) {
    if (app->count("--jobs") && bo.jobs < 1) {
      throw sag::InputError("--jobs: expected an integer >= 1, got " + std::to_string(bo.jobs));
    }
    if (app->count("--scenes") && bo.scenes < 1) {
      throw sag::InputError("--scenes: expected an integer >= 1, got " + std::to_string(bo.scenes));
    }
    if (app->count("--robot")) bo.sets.push_back(robotSet(robot));
    bo.command_line = command_line;
    const sag::app::StopSignals stop;
    const auto j = sag::app::runBenchmark(bo);
    if (const int sig = sag::app::stopSignal()) return sag::app::exitCodeForSignal(sig);
    const auto& all = j["overall"];
    std::printf("%s: %d of %d scenes grasped (%.1f%%, 95%% CI %.1f-%.1f%%) -> %s/benchmark.json, benchmark.md\n",
                j["benchmark"].get<std::string>().c_str(), all["grasped"].get<int>(), all["scenes"].get<int>(),
                100 * all["success_rate"].get<double>(), 100 * all["success_rate_ci95"][0].get<double>(),
                100 * all["success_rate_ci95"][1].get<double>(), bo.out_dir.c_str());
    return 0;
  }
};

struct MergeCommand {
  CLI::App* app = nullptr;
  std::vector<std::string> dirs;
  std::string out;
  void add(CLI::App& root) {
    app = root.add_subcommand("campaign-merge", "Join the shards of one campaign into one table");
    app->add_option("DIRS", dirs, "The shards' --out folders")->required();
    app->add_option("--out", out, "Merged campaign folder")->required();
  }
  int exec(const std::string& command_line) {
    const auto c = sag::app::mergeCampaigns(dirs, out, command_line);
    printCampaign(c, out);
    return 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sag: Search, Approach and Grasp with a torque-controlled quadruped manipulator (MuJoCo)"};
  app.require_subcommand(1);
  auto* info = app.add_subcommand("info", "Describe the robot as loaded and check it (exit 1 when a check fails)");
  bool json = false, keys = false;
  std::string info_robot = sag::kDefaultRobot;
  info->add_flag("--json", json, "Print JSON");
  addRobotOption(info, info_robot)->capture_default_str();
  info->add_flag("--keys", keys, "List every scenario key (config/defaults.yaml): its unit, range and default");
  RunCommand run;
  RenderCommand render;
  ViewCommand view;
  TreeCommand tree;
  CampaignCommand campaign;
  BenchmarkCommand benchmark;
  MergeCommand merge;
  run.add(app);
  render.add(app);
  view.add(app);
  tree.add(app);
  campaign.add(app);
  benchmark.add(app);
  merge.add(app);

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
    if (*info && keys) {
      printKeys();
      return 0;
    }
    if (*info) {
      // The robot as the stand scenario configures it (its robot.yaml over the defaults).
      const auto s = sag::app::loadScenario("stand", {robotSet(info_robot)});
      auto j = sag::app::robotInfo(s.robot.robot, sag::sagRoot() + "/models/scene_arena.xml");
      bool ok = true;
      for (const auto& c : sag::app::checkRobot(s)) {
        j["checks"].push_back({{"name", c.name}, {"ok", c.ok}, {"detail", c.detail}});
        ok = ok && c.ok;
      }
      if (json) std::cout << j.dump(2) << "\n";
      else printInfo(j);
      return ok ? 0 : 1;
    }
    if (*run.app) return run.exec();
    if (*view.app) return view.exec();
    if (*tree.app) return tree.exec();
    if (*campaign.app) return campaign.exec(command_line);
    if (*benchmark.app) return benchmark.exec(command_line);
    if (*merge.app) return merge.exec(command_line);
    if (*render.app) return render.exec();
  } catch (const std::exception& e) {
    const int code = sag::app::exitCodeFor(e);
    std::fprintf(stderr, "sag: %s: %s\n", code == sag::app::kExitBadInput ? "error" : "internal error", e.what());
    return code;
  }
  return sag::app::kExitBadInput;
}
