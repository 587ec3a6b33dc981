// The 1 kHz tick allocates nothing: RobotModel::update and the stand controller, under a counting allocator.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "app/scenario.h"
#include "support/pipeline.h"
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
  test::Pipeline p("trot-in-place", {"camera.enabled=false"});
  long allocations = 0;
  for (int k = 0; k < 3000; ++k) {  // 3 s: stance, swings, touchdowns, QP warm and cold starts
    const RobotState st = p.world.measure().state;
    ActuatorVector tau;
    {
      AllocationScope scope;
      tau = p.control(st);
      if (k > 0) allocations += scope.count();  // the first tick may size the event list
    }
    p.world.setCommand(tau);
    p.world.step();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(p.controller.locomotion()->gait().trotting);
  EXPECT_FALSE(p.controller.locomotion()->supervisor().tripped());
}

TEST(RealTime, ArmImpedanceTickDoesNotAllocate) {
  test::Pipeline p("arm-track", {"camera.enabled=false"});
  long allocations = 0;
  for (int k = 0; k < 1500; ++k) {  // impedance Shelbow + Cartesian wrist while trotting
    const RobotState st = p.world.measure().state;
    ActuatorVector tau;
    {
      AllocationScope scope;
      tau = p.control(st);
      if (k > 0) allocations += scope.count();
    }
    p.world.setCommand(tau);
    p.world.step();
  }
  EXPECT_EQ(allocations, 0);
}
