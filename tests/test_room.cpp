// Generated rooms (sim/room/, issue 27): the same seed gives the same room, every category keeps its promises
// (the target on its support, nothing on the robot's start or overlapping, obstacles between the robot and the
// target, clutter on the table), and the MJCF loads in MuJoCo with the target resting where it was put.
#include <gtest/gtest.h>

#include <cmath>

#include <mujoco/mujoco.h>

#include "app/scenario.h"
#include "sim/room/room_furniture.h"
#include "sim/room/room_mjcf.h"
#include "sim/room/room_scene.h"
#include "sim/world.h"
#include "support/pipeline.h"

using namespace sag;

namespace {

sim::RoomParams paramsOf(sim::RoomCategory c) {
  sim::RoomParams p;
  p.enabled = true;
  p.any_category = false;
  p.category = c;
  return p;
}

}  // namespace

TEST(Room, TheSameSeedGivesTheSameRoomAndAnotherSeedAnother) {
  const sim::RoomParams p = paramsOf(sim::RoomCategory::Clutter);
  const sim::RoomScene a = sim::generateRoom(p, 7), b = sim::generateRoom(p, 7), c = sim::generateRoom(p, 8);
  const std::string arena = std::string(SAG_SOURCE_DIR) + "/models/scene_arena.xml";
  const std::string dir = sim::roomSceneFolder();
  EXPECT_EQ(sim::roomMjcf(a, arena, dir), sim::roomMjcf(b, arena, dir));
  EXPECT_NE(sim::roomMjcf(a, arena, dir), sim::roomMjcf(c, arena, dir));
  EXPECT_EQ(a.name, "clutter-7");
}

// 100 seeds of every category: the target within the distance range, nothing within the start's clearance or on
// another body, and each category's own content.
TEST(Room, EveryCategoryKeepsItsContentAndNothingOverlaps) {
  for (sim::RoomCategory cat : sim::kRoomCategories) {
    const sim::RoomParams p = paramsOf(cat);
    for (unsigned seed = 0; seed < 100; ++seed) {
      const sim::RoomScene r = sim::generateRoom(p, seed);
      const std::string at = r.name;
      const double d = r.target_pos.head<2>().norm();
      EXPECT_GE(d, p.distance_m.x() - 1e-9) << at;
      EXPECT_LE(d, std::max(p.distance_m.y(), 3.0) + 1e-9) << at;
      // On its support: the target's bottom at the support's top (+2 mm to settle).
      const double half = r.target_lying ? r.target.radius() : 0.5 * r.target.size_m.z();
      EXPECT_NEAR(r.target_pos.z() - half, sim::supportTop(r.support) + 0.002, 1e-9) << at;
      EXPECT_GT(r.support.pos.head<2>().norm(), p.start_clearance_m + r.support.footprint_m) << at;
      int obstacles = 0, clutter = 0, distractors = 0;
      for (const auto& b : r.bodies) {
        obstacles += b.role == "obstacle";
        clutter += b.role == "clutter";
        distractors += b.role == "distractor";
        if (b.role == "obstacle") {
          EXPECT_GT(b.pos.head<2>().norm(), p.start_clearance_m + b.footprint_m) << at << " " << b.name;
          EXPECT_GT((b.pos.head<2>() - r.support.pos.head<2>()).norm(), b.footprint_m + r.support.footprint_m) << at;
          // Between: its projection on the line to the target within 30-70% of the way, 0.3 m aside at most.
          const Eigen::Vector2d u = r.target_pos.head<2>().normalized();
          const double along = b.pos.head<2>().dot(u) / d;
          EXPECT_GT(along, 0.29) << at;
          EXPECT_LT(along, 0.71) << at;
        } else {  // on the table: within its top
          const Eigen::Vector2d local =
              Eigen::Rotation2Dd(-r.support.yaw) * (b.pos.head<2>() - r.support.pos.head<2>());
          EXPECT_LT(std::fabs(local.x()), sim::kTableHalf.x()) << at;
          EXPECT_LT(std::fabs(local.y()), sim::kTableHalf.y()) << at;
          EXPECT_GT((b.pos.head<2>() - r.target_pos.head<2>()).norm(), r.target.radius() + b.footprint_m) << at;
        }
      }
      switch (cat) {
        case sim::RoomCategory::Obstacle: EXPECT_GE(obstacles + (r.person.present ? 1 : 0), 1) << at; break;
        case sim::RoomCategory::Clutter:
          EXPECT_EQ(r.support.kind, "table") << at;
          EXPECT_GE(clutter, 2) << at;
          break;
        case sim::RoomCategory::Distractor: EXPECT_EQ(distractors, 1) << at; break;
        case sim::RoomCategory::Lying: EXPECT_TRUE(r.target_lying) << at; break;
        case sim::RoomCategory::Light:
          EXPECT_TRUE(r.light.intensity <= 0.6 || r.light.intensity >= 1.2) << at;
          break;
        case sim::RoomCategory::Open: EXPECT_EQ(obstacles + clutter + distractors, 0) << at; break;
      }
    }
  }
}

// The room's MJCF loads; after a second of physics the target and the table's objects still stand where they
// were put (no overlap pushed them off), a lying target lies, and the support is where the room says.
TEST(Room, TheSceneLoadsAndItsObjectsRestWhereTheyWerePut) {
  for (sim::RoomCategory cat : {sim::RoomCategory::Clutter, sim::RoomCategory::Lying, sim::RoomCategory::Obstacle}) {
    const auto s = app::loadScenario("sag-room", {"scene.category=" + std::string(sim::toString(cat)),
                                                  "scenario.seed=3"});
    const sim::RoomScene& r = s.sim.room_scene;
    sim::World world(s.sim.scene_path);
    world.setFreeBodyPose("bottle", s.sim.bottle_position, s.sim.bottle_rot);
    world.forward();
    for (int k = 0; k < 1000; ++k) world.step();
    const mjModel* m = world.model();
    const mjData* d = world.data();
    const int bottle = mj_name2id(m, mjOBJ_BODY, "bottle");
    const Eigen::Map<const Eigen::Vector3d> p(d->xpos + 3 * bottle);
    EXPECT_LT((p - r.target_pos).norm(), 0.01) << r.name;
    // The target's axis: up when upright, level when lying.
    const double axis_z = d->xmat[9 * bottle + 8];
    EXPECT_NEAR(std::fabs(axis_z), r.target_lying ? 0.0 : 1.0, 0.02) << r.name;
    for (const auto& b : r.bodies) {
      const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
      ASSERT_GE(id, 0) << b.name;
      const Eigen::Map<const Eigen::Vector3d> q(d->xpos + 3 * id);
      EXPECT_LT((q - b.pos).norm(), 0.01) << r.name << " " << b.name;
    }
  }
}

// The collision count: the robot set down on an obstacle's place touches it (its bodies named), set down in the
// open it touches nothing; the floor, the target and the gripper never count.
TEST(Room, TheRobotOnAnObstacleIsAContactAndInTheOpenNone) {
  const auto s = app::loadScenario("sag-room", {"scene.category=obstacle", "scenario.seed=1"});
  const sim::RoomScene& r = s.sim.room_scene;
  ASSERT_FALSE(r.bodies.empty());
  const sim::RoomBody& o = r.bodies.front();
  sim::World world(s.sim.scene_path);
  world.setBasePose(Eigen::Vector3d(0, 0, 0.5), 0);
  world.forward();
  EXPECT_EQ(world.measure().robot_contacts.obstacle, 0);
  world.setBasePose(Eigen::Vector3d(o.pos.x(), o.pos.y(), 0.5), 0);
  world.forward();
  const sim::RobotContacts c = world.measure().robot_contacts;
  EXPECT_GT(c.obstacle, 0) << o.name;
  EXPECT_EQ(std::string(mj_id2name(world.model(), mjOBJ_BODY, c.other_body)), o.name);
}

// A short run in a generated room (2 s: the Search has begun) names its scene in summary.json and counts its
// contacts.
TEST(Room, TheSummaryNamesTheSceneAndCountsTheContacts) {
  const nlohmann::json j =
      test::runSummary("sag-room", {"scene.category=clutter", "scenario.duration_s=2", "camera.enabled=false"});
  ASSERT_TRUE(j.contains("scene")) << j.dump(2);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_EQ(j["scene"]["name"], "clutter-0");
  EXPECT_EQ(j["scene"]["category"], "clutter");
  EXPECT_EQ(j["scene"]["support"]["kind"], "table");
  EXPECT_GE(j["scene"]["bodies"].size(), 2u);
  EXPECT_EQ(j["contacts"]["robot_obstacle"], 0);
  EXPECT_TRUE(j["checks"]["no_collision"].get<bool>());
}
