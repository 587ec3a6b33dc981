// The 1 kHz tick allocates nothing: RobotModel::update and the stand controller, under a counting allocator.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "app/scenario.h"
#include "app/scenario_controller.h"
#include "app/setup.h"
#include "sim/world.h"
#include "locomotion/posture_controller.h"
#include "model/robot_model.h"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace sag;

TEST(RealTime, RobotModelUpdateAndStandControllerDoNotAllocate) {
  const auto s = app::loadScenario("stand", {});
  RobotModel model(robotModelPath());
  locomotion::PostureController controller(s.posture);
  RobotState st;
  st.base_pos = Eigen::Vector3d(0, 0, 0.49);
  st.q = s.q_init;
  st.qd.setConstant(0.1);
  model.update(st);  // warm-up outside the count
  const long before = g_allocations.load();
  ActuatorVector tau = ActuatorVector::Zero();
  for (int k = 0; k < 100; ++k) {
    st.q[k % kNumJoints] += 1e-3;
    model.update(st);
    tau += controller.compute(model, st);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(tau.allFinite());
}

TEST(RealTime, FullLocomotionTickDoesNotAllocate) {
  // Model update + base planner + gait + footholds + trunk QP + legs, while trotting.
  const auto s = app::loadScenario("trot-in-place", {"camera.enabled=false"});
  sim::World world(s.scene_path);
  app::setUpWorld(s, world);
  RobotModel model(robotModelPath());
  app::ScenarioController controller(s, model);
  long allocations = 0;
  for (int k = 0; k < 3000; ++k) {  // 3 s: stance, swings, touchdowns, QP warm and cold starts
    const RobotState st = world.measure().state;
    const long before = g_allocations.load();
    model.update(st);
    const ActuatorVector tau = controller.tick(model, st, world.timestep());
    if (k > 0) allocations += g_allocations.load() - before;  // the first tick may size the event list
    world.setCommand(tau);
    world.step();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(controller.locomotion()->gait().trotting);
  EXPECT_FALSE(controller.locomotion()->supervisor().tripped());
}
