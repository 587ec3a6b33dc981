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

#include "support/alloc_counter.h"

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
  ActuatorVector tau = ActuatorVector::Zero();
  long allocations = 0;
  {
    AllocationScope scope;
    for (int k = 0; k < 100; ++k) {
      st.q[k % kNumJoints] += 1e-3;
      model.update(st);
      tau += controller.compute(model, st);
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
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
    ActuatorVector tau;
    {
      AllocationScope scope;
      model.update(st);
      tau = controller.tick(model, st, world.timestep());
      if (k > 0) allocations += scope.count();  // the first tick may size the event list
    }  // the first tick may size the event list
    world.setCommand(tau);
    world.step();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(controller.locomotion()->gait().trotting);
  EXPECT_FALSE(controller.locomotion()->supervisor().tripped());
}

TEST(RealTime, ArmImpedanceTickDoesNotAllocate) {
  const auto s = app::loadScenario("arm-track", {"camera.enabled=false"});
  sim::World world(s.scene_path);
  app::setUpWorld(s, world);
  RobotModel model(robotModelPath());
  app::ScenarioController controller(s, model);
  long allocations = 0;
  for (int k = 0; k < 1500; ++k) {  // impedance Shelbow + Cartesian wrist while trotting
    const RobotState st = world.measure().state;
    ActuatorVector tau;
    {
      AllocationScope scope;
      model.update(st);
      tau = controller.tick(model, st, world.timestep());
      if (k > 0) allocations += scope.count();  // the first tick may size the event list
    }
    world.setCommand(tau);
    world.step();
  }
  EXPECT_EQ(allocations, 0);
}
