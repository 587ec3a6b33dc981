// A person's hand moves the bottle during a run (sim/object_mover.h): an invisible, collision-free mocap body
// welded to the bottle carries it from one stool to the other, and lets it go there. Nothing writes the
// bottle's qpos or qvel after the set-up: the weld's constraint force moves it, the seat's contact holds it.
#include "sim/object_mover.h"

#include <gtest/gtest.h>

#include "support/input_error.h"
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "common/config.h"
#include "sim/world.h"
#include "support/alloc_counter.h"
#include "support/scratch.h"

namespace {

using Eigen::Vector3d;
using sag::sim::ObjectMove;
using sag::sim::ObjectMover;
using sag::sim::World;

const std::string kScene = std::string(SAG_SOURCE_DIR) + "/models/scene_arena.xml";
constexpr double kBottleOnSeatZ = 0.60;  // seat top 0.50 m + half the bottle's 0.20 m [m]

Vector3d bodyPos(const World& w, int b) {
  const double* p = w.data()->xpos + 3 * b;
  return {p[0], p[1], p[2]};
}
Vector3d bodyZAxis(const World& w, int b) {
  const double* R = w.data()->xmat + 9 * b;  // row-major world <- body
  return {R[2], R[5], R[8]};
}

using sag::test::inputErrorOf;

// The robot out of the way (3 m behind the origin, limp: it folds where it stands, far from both stools),
// the bottle standing on the stool at (1.6, 0.3) and the second stool at (1.6, -1.0).
void setUpTwoStools(World& w) {
  w.setBasePose(Vector3d(-3.0, 0.0, 0.5), 0.0);
  sag::JointVector q = sag::JointVector::Zero();
  for (int l = 0; l < 4; ++l) {
    q[3 * l + 1] = 0.9;
    q[3 * l + 2] = -1.8;
  }
  w.setJointPositions(q);
  w.setStaticBodyPosition("stool", Vector3d(1.6, 0.3, 0.0));
  w.setStaticBodyPosition("stool2", Vector3d(1.6, -1.0, 0.0));
  w.setFreeBodyPosition("bottle", Vector3d(1.6, 0.3, kBottleOnSeatZ));
  w.forward();
}

// ---------------------------------------------------------------------------------------------------------

// From one stool to the other, 1.3 m apart: lifted 0.15 m, carried across and set down over 3 s. The bottle
// ends where it was put, standing on the second seat, at rest.
TEST(ObjectMover, CarriesTheBottleFromOneStoolToTheOther) {
  const auto wall0 = std::chrono::steady_clock::now();
  World w(kScene);
  setUpTwoStools(w);
  const int bottle = w.bodyId("bottle");
  const int carrier = w.bodyId("carrier");
  const int weld = mj_name2id(w.model(), mjOBJ_EQUALITY, "carry_bottle");
  ASSERT_GE(weld, 0);
  const Vector3d goal(1.6, -1.0, kBottleOnSeatZ);
  w.addObjectMove(ObjectMove{1.0, 3.0, goal});

  const auto step_until = [&](double t_end, auto&& each) {
    while (w.time() < t_end - 1e-9) {
      w.step();
      each();
    }
  };
  // 0.5 s: the bottle settles on the seat (the weld is off, the carrier parked far away).
  step_until(0.5, [] {});
  const Vector3d settled = bodyPos(w, bottle);
  EXPECT_NEAR(settled.z(), kBottleOnSeatZ, 2e-3);
  EXPECT_EQ(w.model()->eq_active[weld], 0);

  // Until the hand takes it at 1.0 s, it stays put.
  step_until(1.0, [] {});
  const Vector3d at_take = bodyPos(w, bottle);
  EXPECT_LT((at_take - settled).norm(), 1e-4);

  // The move: the hand takes the bottle where it stands (no jump), carries it with it and lets go at 4.0 s.
  double max_speed = 0, max_lag = 0, max_z = 0, first_ms_jump = 0;
  long allocations = 0;
  {
    AllocationScope scope;
    step_until(4.0 - 1e-3, [&] {
      const double* v = w.data()->qvel + w.model()->jnt_dofadr[w.model()->body_jntadr[bottle]];
      max_speed = std::max(max_speed, Vector3d(v[0], v[1], v[2]).norm());
      max_lag = std::max(max_lag, (bodyPos(w, bottle) - bodyPos(w, carrier)).norm());
      max_z = std::max(max_z, bodyPos(w, bottle).z());
      if (w.time() < 1.0 + 5e-3) first_ms_jump = std::max(first_ms_jump, (bodyPos(w, bottle) - at_take).norm());
      EXPECT_EQ(w.model()->eq_active[weld], 1);
    });
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0) << "heap allocations while carrying";
  // Path 0.15 + 1.30 + 0.15 = 1.6 m in 3 s: min-jerk peak speed 1.875 * 1.6 / 3 = 1.0 m/s.
  EXPECT_LT(max_speed, 1.2);
  EXPECT_GT(max_speed, 0.8);
  EXPECT_NEAR(max_z, kBottleOnSeatZ + 0.15, 5e-3);  // lifted by lift_m
  EXPECT_LT(first_ms_jump, 1e-3);                    // taken where it stood
  EXPECT_LT(max_lag, 0.03);                          // the hand holds it firmly

  // Let go; a second later the bottle stands on the second stool where it was put, and over the next second it
  // stays there. (It is not perfectly still: MuJoCo 2.2 gives one contact point between two cylinders, and a
  // bottle standing on it keeps a micro-rocking of a few mm/s at the rim, 0.01 mm at its centre. A bottle
  // dropped 1 mm off-centre on the first stool does the same; the mover adds nothing to it.)
  step_until(5.0, [] {});
  EXPECT_EQ(w.model()->eq_active[weld], 0);
  const Vector3d p_rest = bodyPos(w, bottle);
  double drift = 0, max_rest_speed = 0, max_rest_spin = 0;
  step_until(6.0, [&] {
    const double* v = w.data()->qvel + w.model()->jnt_dofadr[w.model()->body_jntadr[bottle]];
    drift = std::max(drift, (bodyPos(w, bottle) - p_rest).norm());
    max_rest_speed = std::max(max_rest_speed, Vector3d(v[0], v[1], v[2]).norm());
    max_rest_spin = std::max(max_rest_spin, Vector3d(v[3], v[4], v[5]).norm());
  });
  const Vector3d p = bodyPos(w, bottle);
  const double err_xy = (p - goal).head<2>().norm();
  const double tilt_deg = std::acos(std::clamp(bodyZAxis(w, bottle).z(), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(err_xy, 0.01);
  EXPECT_NEAR(p.z(), kBottleOnSeatZ, 5e-3);
  EXPECT_NEAR(p.z(), settled.z(), 5e-4);  // as deep in the seat as on the first stool
  EXPECT_LT(tilt_deg, 5.0);
  EXPECT_LT(drift, 2e-4);
  EXPECT_LT(max_rest_speed, 0.015);
  EXPECT_LT(max_rest_spin, 0.15);
  EXPECT_EQ(w.warnings().total, 0) << w.warnings().text;

  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf(
      "settled z %.4f m; take jump %.2e m; max speed %.3f m/s; max lift z %.4f m; max lag %.4f m; final "
      "(%.4f, %.4f, %.4f) m, err_xy %.2e m, dz %.2e m, tilt %.3f deg; over 5-6 s: drift %.2e m, max speed "
      "%.2e m/s, max spin %.2e rad/s; wall %.2f s\n",
      settled.z(), first_ms_jump, max_speed, max_z, max_lag, p.x(), p.y(), p.z(), err_xy, p.z() - kBottleOnSeatZ,
      tilt_deg, drift, max_rest_speed, max_rest_spin, wall_s);
}

// A move to the floor, then another back onto the first stool: moves run in sequence, the weld off between.
TEST(ObjectMover, MovesRunInSequence) {
  World w(kScene);
  setUpTwoStools(w);
  const int bottle = w.bodyId("bottle");
  const int weld = mj_name2id(w.model(), mjOBJ_EQUALITY, "carry_bottle");
  const Vector3d on_floor(1.0, 0.3, 0.10), on_stool(1.6, 0.3, kBottleOnSeatZ);
  w.addObjectMove(ObjectMove{0.2, 1.5, on_floor});
  w.addObjectMove(ObjectMove{2.5, 2.0, on_stool, 0.10});
  while (w.time() < 2.4) w.step();
  EXPECT_EQ(w.model()->eq_active[weld], 0);
  EXPECT_LT((bodyPos(w, bottle) - on_floor).norm(), 5e-3);
  while (w.time() < 5.5) w.step();
  EXPECT_EQ(w.model()->eq_active[weld], 0);
  EXPECT_LT((bodyPos(w, bottle) - on_stool).head<2>().norm(), 0.01);
  EXPECT_NEAR(bodyPos(w, bottle).z(), kBottleOnSeatZ, 5e-3);
  EXPECT_EQ(w.warnings().total, 0) << w.warnings().text;
}

// The weld data the mover writes is the relative pose MuJoCo's own compiler computes for the same two poses
// (here a rotated mocap body and a rotated free body), and it makes the constraint error zero.
TEST(ObjectMover, WeldDataIsTheCompilersRelativePose) {
  const std::string xml = sag::test::scratchPath("object_mover_weld.xml");
  std::ofstream(xml) << R"(<mujoco>
  <worldbody>
    <body name="hand" mocap="true" pos="0.3 -0.2 0.5" quat="0.9 0.1 0.3 -0.2"/>
    <body name="cup" pos="1 2 0.7" quat="0.5 -0.4 0.2 0.6"><freejoint/><geom type="sphere" size="0.1"/></body>
  </worldbody>
  <equality><weld name="grip" body1="hand" body2="cup"/></equality>
</mujoco>)";
  char error[1000] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  const int hand = mj_name2id(m, mjOBJ_BODY, "hand"), cup = mj_name2id(m, mjOBJ_BODY, "cup");
  const int grip = mj_name2id(m, mjOBJ_EQUALITY, "grip");
  mjtNum data[mjNEQDATA];
  for (int k = 0; k < mjNEQDATA; ++k) data[k] = -7;  // overwritten, except the torque scale
  sag::sim::setWeldRelativePose(data, d->xpos + 3 * hand, d->xquat + 4 * hand, d->xpos + 3 * cup,
                                d->xquat + 4 * cup);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(data[k], m->eq_data[mjNEQDATA * grip + k], 1e-12) << "eq_data " << k;
  EXPECT_EQ(data[10], -7);

  for (int k = 0; k < 10; ++k) m->eq_data[mjNEQDATA * grip + k] = data[k];
  m->eq_active[grip] = 1;
  mj_forward(m, d);
  ASSERT_EQ(d->ne, 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(d->efc_pos[i], 0, 1e-12) << "weld error row " << i;
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Missing or wrong elements are InputErrors that name them.
TEST(ObjectMover, UnknownNamesAreInputErrorsNamingThem) {
  World w(kScene);
  const mjModel* m = w.model();
  EXPECT_NO_THROW(ObjectMover(m, "carrier", "carry_bottle", "bottle"));
  const std::string no_carrier = inputErrorOf([&] { ObjectMover(m, "hand", "carry_bottle", "bottle"); });
  EXPECT_NE(no_carrier.find("'hand'"), std::string::npos) << no_carrier;
  const std::string no_weld = inputErrorOf([&] { ObjectMover(m, "carrier", "grip", "bottle"); });
  EXPECT_NE(no_weld.find("'grip'"), std::string::npos) << no_weld;
  const std::string no_object = inputErrorOf([&] { ObjectMover(m, "carrier", "carry_bottle", "cup"); });
  EXPECT_NE(no_object.find("'cup'"), std::string::npos) << no_object;
  const std::string not_mocap = inputErrorOf([&] { ObjectMover(m, "stool", "carry_bottle", "bottle"); });
  EXPECT_NE(not_mocap.find("'stool' is not a mocap body"), std::string::npos) << not_mocap;
  const std::string not_free = inputErrorOf([&] { ObjectMover(m, "carrier", "carry_bottle", "stool2"); });
  EXPECT_NE(not_free.find("'stool2' has no free joint"), std::string::npos) << not_free;
}

TEST(ObjectMover, InvalidMovesAreInputErrors) {
  World w(kScene);
  w.addObjectMove(ObjectMove{1.0, 2.0, Vector3d(1, 0, 0.1)});
  const std::string overlap = inputErrorOf([&] { w.addObjectMove(ObjectMove{2.5, 1.0, Vector3d(1, 0, 0.1)}); });
  EXPECT_NE(overlap.find("before the previous move ends"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("scene_arena.xml"), std::string::npos) << overlap;
  EXPECT_NE(inputErrorOf([&] { w.addObjectMove(ObjectMove{4.0, 0.0, Vector3d(1, 0, 0.1)}); }), "");
  EXPECT_NE(inputErrorOf([&] { w.addObjectMove(ObjectMove{4.0, 1.0, Vector3d(NAN, 0, 0.1)}); }), "");
  EXPECT_EQ(inputErrorOf([&] { w.addObjectMove(ObjectMove{3.0, 1.0, Vector3d(1, 0, 0.1)}); }), "");
}

}  // namespace
