// The real pipeline for tests and benchmarks, without the runner's files: the MuJoCo world, the controller's
// RobotModel and the robot's three stages (perception, behaviour, whole-body controller) ticking at 1 kHz,
// without the camera; and a run of a scenario through the runner.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/runner.h"
#include "app/scenario.h"
#include "app/stages.h"
#include "app/setup.h"
#include "model/robot_model.h"
#include "sim/world.h"

namespace sag::test {

struct Pipeline {
  app::Scenario s;
  sim::World world;
  RobotModel model;
  app::RobotStages robot;

  explicit Pipeline(const std::string& scenario, const std::vector<std::string>& sets = {})
      : s(app::loadScenario(scenario, sets)), world(s.sim.scene_path), model(robotModelPath()), robot(s, model) {
    app::setUpWorld(s, world);
  }
  // The robot's part of a tick (what runs on the robot): estimated state in, torques out.
  const ActuatorVector& control(const RobotState& st) {
    model.update(st);
    return robot.tick(model, st, nullptr, world.timestep());
  }
  const control::WholeBodyOutput& out() const { return robot.wbc().output(); }
  // One full tick; returns the torques the world applied (after clamping).
  const ActuatorVector& tick() {
    world.setCommand(control(world.measure().state));
    world.step();
    return world.appliedCommand();
  }
  void run(double seconds) {
    for (int k = 0; k < static_cast<int>(seconds / world.timestep()); ++k) tick();
  }
};

// Runs a scenario through the runner (no video, no progress) into a temporary folder; returns summary.json.
inline nlohmann::json runSummary(const std::string& scenario, const std::vector<std::string>& sets = {},
                                 bool* success = nullptr) {
  const auto s = app::loadScenario(scenario, sets);
  app::RunOptions o;
  // One folder per test (ctest runs tests in parallel).
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string tag = info ? std::string(info->test_suite_name()) + "." + info->name() : scenario;
  o.out_dir = (std::filesystem::temp_directory_path() / ("sag_test_" + tag)).string();
  o.video = false;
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
