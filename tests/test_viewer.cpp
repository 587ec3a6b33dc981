// The viewer's parts that need no display: the keys' effect on the teleop commands (app/viewer_controls.h), the
// teleop hook of the robot (behavior/teleop.h, Robot::setTeleop) and the world's mouse push
// (World::setPerturbation). The window itself: tests/viewer_xvfb.sh (ctest -L viewer).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/viewer.h"
#include "app/viewer_controls.h"
#include "support/pipeline.h"

namespace sag::app {
namespace {

locomotion::BaseLimits limits() {
  locomotion::BaseLimits l;
  l.max_vx = 0.25;
  l.max_yaw_rate = 0.3;
  return l;
}

TEST(ViewerControls, EachPressAddsAStepClampedToTheLimits) {
  ViewerControls c;
  c.teleop = initialTeleop(locomotion::BaseCommand{0.4, 0.1, 0.2, 0.5, 0.05});
  EXPECT_TRUE(c.teleop.active);
  EXPECT_EQ(c.teleop.base.vx, 0.0);  // velocities start at zero, the height and pitch are the scenario's
  EXPECT_EQ(c.teleop.base.height, 0.5);
  EXPECT_EQ(c.teleop.base.pitch, 0.05);
  EXPECT_TRUE(applyAction(ViewerAction::Forward, c, limits()));
  EXPECT_TRUE(applyAction(ViewerAction::Forward, c, limits()));
  EXPECT_NEAR(c.teleop.base.vx, 0.2, 1e-12);
  EXPECT_TRUE(applyAction(ViewerAction::Forward, c, limits()));
  EXPECT_NEAR(c.teleop.base.vx, 0.25, 1e-12);              // clamped at max_vx
  EXPECT_FALSE(applyAction(ViewerAction::Forward, c, limits()));  // nothing more
  for (int i = 0; i < 5; ++i) applyAction(ViewerAction::TurnRight, c, limits());
  EXPECT_NEAR(c.teleop.base.yaw_rate, -0.3, 1e-12);
  applyAction(ViewerAction::Left, c, limits());
  EXPECT_NEAR(c.teleop.base.vy, 0.1, 1e-12);
  EXPECT_TRUE(applyAction(ViewerAction::ZeroVelocity, c, limits()));
  EXPECT_EQ(c.teleop.base.vx, 0.0);
  EXPECT_EQ(c.teleop.base.vy, 0.0);
  EXPECT_EQ(c.teleop.base.yaw_rate, 0.0);
  for (int i = 0; i < 30; ++i) applyAction(ViewerAction::HeightUp, c, limits());
  EXPECT_NEAR(c.teleop.base.height, limits().max_height, 1e-12);
  for (int i = 0; i < 30; ++i) applyAction(ViewerAction::PitchDown, c, limits());
  EXPECT_NEAR(c.teleop.base.pitch, limits().max_pitch, 1e-12);
  EXPECT_TRUE(applyAction(ViewerAction::ToggleTrot, c, limits()));
  EXPECT_TRUE(c.teleop.trot);
}

TEST(ViewerControls, TheBehaviourTakesOverAndTheTeleopKeysStop) {
  ViewerControls c;
  c.teleop = initialTeleop({});
  EXPECT_TRUE(applyAction(ViewerAction::StartBehaviour, c, limits()));
  EXPECT_FALSE(c.teleop.active);
  EXPECT_FALSE(applyAction(ViewerAction::Forward, c, limits()));  // the behaviour's commands now
  EXPECT_EQ(c.teleop.base.vx, 0.0);
  EXPECT_FALSE(applyAction(ViewerAction::StartBehaviour, c, limits()));
}

TEST(ViewerControls, PauseStepAndSlowMotion) {
  ViewerControls c;
  EXPECT_FALSE(applyAction(ViewerAction::Step, c, limits()));  // a step only while paused
  applyAction(ViewerAction::Pause, c, limits());
  EXPECT_TRUE(c.paused);
  applyAction(ViewerAction::Step, c, limits());
  applyAction(ViewerAction::Step, c, limits());
  EXPECT_EQ(c.steps, 2);
  applyAction(ViewerAction::Slower, c, limits());
  EXPECT_EQ(c.speed, 0.5);
  for (int i = 0; i < 20; ++i) applyAction(ViewerAction::Slower, c, limits());
  EXPECT_EQ(c.speed, ViewerControls::kMinSpeed);
  for (int i = 0; i < 20; ++i) applyAction(ViewerAction::Faster, c, limits());
  EXPECT_EQ(c.speed, ViewerControls::kMaxSpeed);
  applyAction(ViewerAction::Reset, c, limits());
  EXPECT_TRUE(c.reset);
}

TEST(StagesTeleop, TheTeleopCommandReachesTheControllerUntilTheBehaviourTakesOver) {
  test::Pipeline p("trot-in-place");
  behavior::Teleop t = initialTeleop(p.s.robot.behaviour.script.command);
  t.base.vx = 0.2;
  t.base.yaw_rate = -0.1;
  p.robot.setTeleop(&t);
  p.run(0.05);
  RobotReport rec = p.robot.report();
  EXPECT_STREQ(rec.phase, "teleop");
  EXPECT_EQ(rec.references.base.vx, 0.2);
  EXPECT_EQ(rec.references.base.yaw_rate, -0.1);
  EXPECT_FALSE(rec.references.trot);
  EXPECT_FALSE(rec.references.visual_servo);
  EXPECT_GT(p.out().base_cmd.vx, 0.0);  // the planner ramps towards it
  t.active = false;                      // 'G': the scenario's script from now on (zero velocity, its trot times)
  p.run(0.01);
  rec = p.robot.report();
  EXPECT_STREQ(rec.phase, "script");
  EXPECT_EQ(rec.references.base.vx, 0.0);
}

TEST(WorldPerturbation, ASpringForceTowardsTheDraggedPointThatEndsWithTheDrag) {
  test::Pipeline p("stand");
  sim::World& w = p.world;
  const int trunk = w.bodyId("trunk");
  mjvPerturb pert;
  mjv_defaultPerturb(&pert);
  pert.select = trunk;
  pert.active = mjPERT_TRANSLATE;
  const mjData* d = w.data();
  // MuJoCo 2.2 anchors the spring at xipos + R localpos (the COM for localpos 0), as mjv_initPerturb does.
  for (int i = 0; i < 3; ++i) pert.refpos[i] = d->xipos[3 * trunk + i];
  pert.refpos[1] += 0.1;  // dragged 10 cm to the left
  for (int i = 0; i < 4; ++i) pert.refquat[i] = d->xquat[4 * trunk + i];
  w.setPerturbation(pert);
  const Eigen::Vector3d f = w.perturbationForce();
  // stiffness (<visual><map stiffness>: 100) times an effective mass of the trunk's subtree: ~1.3 kN here.
  EXPECT_GT(f.y(), 100.0) << f.transpose();
  EXPECT_LT(std::abs(f.x()) + std::abs(f.z()), 0.01 * f.y()) << f.transpose();
  {  // grabbed at a point off the COM (mjv_initPerturb, as a Ctrl + drag starts), not dragged: no force
    mjvScene scn;
    mjv_defaultScene(&scn);
    mjv_makeScene(w.model(), &scn, 2000);
    mjvOption opt;
    mjv_defaultOption(&opt);
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    mjvPerturb at = pert;
    at.localpos[0] = 0.3;
    at.localpos[1] = 0.1;
    mjv_updateScene(w.model(), const_cast<mjData*>(d), &opt, &at, &cam, mjCAT_ALL, &scn);
    mjv_initPerturb(w.model(), d, &scn, &at);
    // MuJoCo 2.2 starts the spring at the body's COM (refpos = xipos) and pulls the COM: no force yet.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(at.refpos[i], d->xipos[3 * trunk + i], 1e-12);
    w.setPerturbation(at);
    EXPECT_LT(w.perturbationForce().norm(), 1e-6 * f.norm()) << w.perturbationForce().transpose();
    mjv_freeScene(&scn);
  }
  const Eigen::Vector3d p0 = w.measure().state.base_pos;
  for (int k = 0; k < 300; ++k) {
    w.setPerturbation(pert);
    p.tick();
  }
  EXPECT_GT(w.measure().state.base_pos.y() - p0.y(), 0.005);  // pushed, not placed
  pert.active = 0;
  w.setPerturbation(pert);
  EXPECT_EQ(w.perturbationForce().norm(), 0.0);
  for (int b = 0; b < w.model()->nbody; ++b) {
    for (int i = 0; i < 6; ++i) EXPECT_EQ(d->xfrc_applied[6 * b + i], 0.0);
  }
}

// `sag ARGS` without a display (never a window, whatever the environment's DISPLAY): its output, its exit code.
std::string sagWithoutDisplay(const std::string& args, int& code) {
  FILE* p = popen(("env -u DISPLAY " + std::string(SAG_BINARY) + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(ViewerCli, WithoutADisplayItSaysHowToRunUnderXvfbAndExits2) {
  int code = -1;
  const std::string msg = sagWithoutDisplay("view stand", code);
  EXPECT_EQ(code, 2) << msg;
  if (viewerAvailable()) {
    EXPECT_NE(msg.find("no display"), std::string::npos) << msg;
    EXPECT_NE(msg.find("xvfb-run"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("built without GLFW"), std::string::npos) << msg;
  }
}

TEST(ViewerCli, BadFlagsAndScenariosAreExitCode2) {
  int code = -1;
  std::string msg = sagWithoutDisplay("view stand --fps 0", code);
  EXPECT_EQ(code, 2) << msg;
  msg = sagWithoutDisplay("view no-such-scenario", code);
  EXPECT_EQ(code, 2) << msg;
  msg = sagWithoutDisplay("view stand --set no.such.key=1", code);
  EXPECT_EQ(code, 2) << msg;
}

}  // namespace
}  // namespace sag::app
