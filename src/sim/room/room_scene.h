// A room for the SAG (issue 27): a seeded draw of where the target stands (a stool 0.40-0.80 m or a 0.75 m
// table, upright or lying), what stands between the robot and it (boxes, a chair, a wall segment, a person),
// what else is on the table (cans, boxes, cups of other colours, or a second object of the target's colour), and
// the light. Plain data: room_mjcf.h writes it into the arena's MJCF at set-up (nothing is moved by hand).
// World frame: the robot starts at the origin facing +x; z up; sizes are half-extents as MJCF writes them [m].
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace sag::sim {

enum class RoomCategory { Open, Obstacle, Clutter, Lying, Distractor, Light };
inline constexpr RoomCategory kRoomCategories[] = {RoomCategory::Open,  RoomCategory::Obstacle,
                                                   RoomCategory::Clutter, RoomCategory::Lying,
                                                   RoomCategory::Distractor, RoomCategory::Light};
const char* toString(RoomCategory c);
bool roomCategoryFrom(const std::string& name, RoomCategory& out);

enum class TargetKind { Bottle, Can, Box };
const char* toString(TargetKind k);

// objects.target: what the robot is to grasp.
struct TargetSpec {
  TargetKind kind = TargetKind::Bottle;
  Eigen::Vector3d size_m = {0.066, 0.066, 0.20};  // bottle, can: diameter, diameter, height; box: x, y, z [m]
  Eigen::Vector4d rgba = {0.05, 0.20, 0.85, 1.0};  // the bottle's blue
  double mass_kg = 0.40;
  double radius() const { return 0.5 * size_m.x(); }
};

// scene.*
struct RoomParams {
  bool enabled = false;                // scene.generate: draw a room (false: the scenario's own arena)
  bool any_category = true;            // scene.category = any: the category from the seed too
  RoomCategory category = RoomCategory::Open;
  Eigen::Vector2d distance_m = {1.5, 3.5};  // the target from the robot's start, horizontal [m] (obstacle: >= 3)
  double start_clearance_m = 1.0;      // nothing within this of the robot's start [m] (its trunk is 1.5 m long)
  TargetSpec target;
};

struct RoomGeom {
  enum class Type { Box, Cylinder } type = Type::Box;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();   // in the body's frame [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: half-extents; cylinder: radius, -, half-height [m]
  Eigen::Vector4d rgba = {0.5, 0.5, 0.5, 1};
};

// One body of the room. Role: what it is for the metrics and the benchmark ("support", "obstacle", "clutter",
// "distractor"); a free body (clutter on the table) has a free joint and falls under gravity like the target.
struct RoomBody {
  std::string name, role, kind;  // kind: "box", "chair", "wall", "stool", "table", "can", "cup"
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double yaw = 0;                // about z [rad]
  bool free = false;
  double mass_kg = 0;
  double footprint_m = 0;        // radius of a circle about pos that holds it, horizontal [m]
  std::vector<RoomGeom> geoms;
};

struct RoomLight {
  double intensity = 1.0;                               // x the arena's light
  Eigen::Vector3d dir = {0.3, 0.2, -1.0};               // the sun's direction, world
  Eigen::Vector3d tint = Eigen::Vector3d::Ones();       // RGB factors (warm: more red, cool: more blue)
  std::string tint_name = "neutral";
};

// A person standing still (the scene's person2), for the obstacle category.
struct RoomPerson {
  bool present = false;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double yaw = 0;
};

struct RoomScene {
  RoomCategory category = RoomCategory::Open;
  std::string name;         // "<category>-<seed>", and the variant ("near", "far", "behind", ...)
  std::string variant;
  unsigned seed = 0;
  RoomBody support;         // the stool or the table under the target (the arena's body "stool")
  Eigen::Vector3d target_pos = Eigen::Vector3d::Zero();  // the target's centre [m]
  double target_yaw = 0;
  bool target_lying = false;
  TargetSpec target;
  std::vector<RoomBody> bodies;  // obstacles, clutter, a distractor
  RoomPerson person;
  RoomLight light;
};

// (params, seed) => the room; the same pair gives the same room. Throws std::runtime_error if no placement
// without overlaps is found (it retries 200 times per item).
RoomScene generateRoom(const RoomParams& p, unsigned seed);

}  // namespace sag::sim
