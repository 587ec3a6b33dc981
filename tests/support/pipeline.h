// The real pipeline for tests and benchmarks, without the runner's files: the Simulation (app/simulation.h) of a
// scenario, without the camera: the MuJoCo world and the robot's computer (robot/robot.h) ticking at 1 kHz; and a
// run of a scenario through the runner.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/runner.h"
#include "app/scenario.h"
#include "app/simulation.h"
#include "robot/robot.h"
#include "sim/world.h"
#include "test_robot.h"

namespace sag::test {

// The scenario on the test's robot: robot.name set first, so the test's own keys still override.
inline app::Scenario loadTestScenario(const std::string& scenario, const std::vector<std::string>& sets) {
  std::vector<std::string> all;
  if (!testRobot().empty()) all.push_back("robot.name=" + testRobot());
  all.insert(all.end(), sets.begin(), sets.end());
  return app::loadScenario(scenario, all);
}

struct Pipeline {
  app::Scenario s;
  app::Simulation sim;
  sim::World& world;
  Robot& robot;
  const RobotModel& model;  // the robot's own (updated with the state it was given at its last tick)

  explicit Pipeline(const std::string& scenario, const std::vector<std::string>& sets = {})
      : s(loadTestScenario(scenario, sets)), sim(s), world(sim.world()), robot(sim.robot()), model(robot.model()) {}
  // What ideal sensors read of the world now: the truth's joints, the IMU, the torques the world applied at its
  // last step, and the base's reference (the robot reads it only with estimation.source=truth). Tests change these
  // readings, not the world.
  RobotSensors readSensors() const {
    RobotSensors r;
    const sim::Measurements m = world.measure();
    sensorsOf(m.state, r);
    r.imu = {m.imu_acc, m.imu_gyro};
    r.tau_measured = world.appliedCommand();
    return r;
  }
  // The robot's part of a tick (what runs on the robot) on these readings: torques out.
  const ActuatorVector& control(const RobotSensors& r) { return robot.tick(r).tau; }
  const ActuatorVector& control() { return control(readSensors()); }
  const control::WholeBodyOutput& out() const { return robot.wbc().output(); }
  // One Simulation step; returns the torques the world applied (after clamping). After a fall the world steps
  // on (the runner would stop there; tests watch what follows).
  const ActuatorVector& tick() {
    if (sim.step() == app::StepStatus::Fell) world.step();
    return world.appliedCommand();
  }
  void run(double seconds) {
    for (int k = 0; k < static_cast<int>(seconds / world.timestep()); ++k) tick();
  }
};

// The test robot's mass over the paper robot's (each MuJoCo's subtree mass of its base body): the paper's tests
// size pushes for 140 kg; on another robot they are scaled by this, as its robot.yaml scales the scenarios' pushes.
inline double massRatio() {
  static const double ratio = [] {
    auto mass = [](const app::Scenario& s) {
      const app::Simulation sim(s);
      return sim.world().model()->body_subtreemass[sim.world().robotIds().base_body];
    };
    return mass(loadTestScenario("stand", {"camera.enabled=false"})) /
           mass(app::loadScenario("stand", {"camera.enabled=false", "robot.name=hyqreal_gen3"}));
  }();
  return ratio;
}

// The test robot's floating base body (the paper's robot: trunk), for keys that name it (pushes).
inline std::string baseBody() { return loadTestScenario("stand", {"camera.enabled=false"}).robot.robot.base_body; }

// Runs a scenario through the runner (no video, no run.mcap, no progress) into a temporary folder; returns summary.json.
inline nlohmann::json runSummary(const std::string& scenario, const std::vector<std::string>& sets = {},
                                 bool* success = nullptr) {
  const auto s = loadTestScenario(scenario, sets);
  app::RunOptions o;
  // One folder per test and robot (ctest runs tests in parallel).
  o.out_dir = (std::filesystem::temp_directory_path() / ("sag_test_" + testTag(scenario))).string();
  o.video = false;
  o.mcap = false;  // run.mcap has its own tests (test_scenario_mcap, test_mcap_writer)
  o.progress = false;
  const auto r = app::runScenario(s, o);
  if (success) *success = r.success;
  nlohmann::json j = r.summary;
  j["out_dir"] = r.out_dir;
  return j;
}

// The supervisor's monitors that saw a violation in a run (summary.json's supervisor.monitors), as
// "name: ticks at first_s, worst_excess unit at joint; ...", or "" when every monitor stayed silent.
inline std::string monitorViolations(const nlohmann::json& summary) {
  std::string out;
  for (const auto& [name, m] : summary["supervisor"]["monitors"].items()) {
    if (m["ticks"].get<long>() == 0) continue;
    out += name + ": " + std::to_string(m["ticks"].get<long>()) + " ticks from " + m["first_s"].dump();
    if (m.contains("worst_excess")) out += ", worst excess " + m["worst_excess"].dump() + " " + m["unit"].get<std::string>();
    if (m.contains("worst_at")) out += " at " + m["worst_at"].get<std::string>();
    out += "; ";
  }
  return out;
}

// How many events of this name a run wrote to its events.jsonl (summary["out_dir"] from runSummary).
inline int countEvents(const nlohmann::json& summary, const std::string& what) {
  std::ifstream in(summary["out_dir"].get<std::string>() + "/events.jsonl");
  int n = 0;
  for (std::string line; std::getline(in, line);) n += nlohmann::json::parse(line)["event"] == what;
  return n;
}

}  // namespace sag::test
