// One full RobotModel update (kinematics, M, h, 4 foot + wrist + EE + camera Jacobians) and one physics step.
#include <benchmark/benchmark.h>

#include "app/scenario.h"
#include "app/simulation.h"
#include "robot/locomotion/posture_controller.h"
#include "robot/model/robot_model.h"
#include "sim/world.h"

using namespace sag;

static void BM_RobotModelUpdate(benchmark::State& state) {
  const auto s = app::loadScenario("stand", {});
  RobotModel model(robotModelPath());
  RobotState st;
  st.base_pos = Eigen::Vector3d(0, 0, 0.49);
  st.q = s.sim.q_init;
  st.qd.setConstant(0.1);
  for (auto _ : state) {
    st.q[0] += 1e-9;
    model.update(st);
    benchmark::DoNotOptimize(model.M().data());
  }
}
BENCHMARK(BM_RobotModelUpdate)->Unit(benchmark::kMicrosecond);

// The foundation's posture controller (the `stand-posture` scenario): model update + PD + gravity compensation.
static void BM_PostureControlTick(benchmark::State& state) {
  const auto s = app::loadScenario("stand-posture", {});
  RobotModel model(robotModelPath());
  locomotion::PostureController controller(s.robot.wbc.posture);
  RobotState st;
  st.base_pos = Eigen::Vector3d(0, 0, 0.49);
  st.q = s.sim.q_init;
  for (auto _ : state) {
    model.update(st);
    benchmark::DoNotOptimize(controller.compute(model, st));
  }
}
BENCHMARK(BM_PostureControlTick)->Unit(benchmark::kMicrosecond);

static void BM_PhysicsStepStanding(benchmark::State& state) {
  const auto s = app::loadScenario("stand", {});
  sim::World world(s.sim.scene_path);
  app::setUpWorld(s, world);
  RobotModel model(robotModelPath());
  locomotion::PostureController controller(s.robot.wbc.posture);
  for (int k = 0; k < 500; ++k) {  // settle on the feet first
    const RobotState st = world.measure().state;
    model.update(st);
    world.setCommand(controller.compute(model, st));
    world.step();
  }
  for (auto _ : state) world.step();
}
BENCHMARK(BM_PhysicsStepStanding)->Unit(benchmark::kMicrosecond);
