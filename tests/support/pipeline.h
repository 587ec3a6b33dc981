// The real pipeline for tests and benchmarks, without the runner's files: the MuJoCo world, the controller's
// RobotModel and the scenario's controller ticking at 1 kHz; and a run of a scenario through the runner.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/runner.h"
#include "app/scenario.h"
#include "app/scenario_controller.h"
#include "app/setup.h"
#include "model/robot_model.h"
#include "sim/world.h"

namespace sag::test {

struct Pipeline {
  app::Scenario s;  // first: the controller keeps a reference to it
  sim::World world;
  RobotModel model;
  app::ScenarioController controller;

  explicit Pipeline(const std::string& scenario, const std::vector<std::string>& sets = {})
      : s(app::loadScenario(scenario, sets)), world(s.scene_path), model(robotModelPath()), controller(s, model) {
    app::setUpWorld(s, world);
  }
  // The controller's part of a tick (what runs on the robot): estimated state in, torques out.
  ActuatorVector control(const RobotState& st) {
    model.update(st);
    return controller.tick(model, st, world.timestep());
  }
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
  o.out_dir = (std::filesystem::temp_directory_path() / ("sag_test_" + scenario)).string();
  o.video = false;
  o.progress = false;
  const auto r = app::runScenario(s, o);
  if (success) *success = r.success;
  return r.summary;
}

}  // namespace sag::test
