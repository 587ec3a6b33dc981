#include "sim/room/room_scene.h"

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

#include "sim/room/room_furniture.h"

namespace sag::sim {

const char* toString(RoomCategory c) {
  switch (c) {
    case RoomCategory::Open: return "open";
    case RoomCategory::Obstacle: return "obstacle";
    case RoomCategory::Clutter: return "clutter";
    case RoomCategory::Lying: return "lying";
    case RoomCategory::Distractor: return "distractor";
    case RoomCategory::Light: return "light";
  }
  return "open";
}

bool roomCategoryFrom(const std::string& name, RoomCategory& out) {
  for (RoomCategory c : kRoomCategories) {
    if (name == toString(c)) {
      out = c;
      return true;
    }
  }
  return false;
}

const char* toString(TargetKind k) {
  switch (k) {
    case TargetKind::Bottle: return "bottle";
    case TargetKind::Can: return "can";
    case TargetKind::Box: return "box";
  }
  return "bottle";
}

namespace {

constexpr int kTries = 200;
constexpr double kObstacleDistance = 3.0;  // the obstacle category's nearest target [m]: an obstacle fits between

class Draw {
 public:
  explicit Draw(unsigned seed) : gen_(static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ull + 27u) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen_); }
  bool chance(double p) { return uniform(0, 1) < p; }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }

 private:
  std::mt19937_64 gen_;
};

Eigen::Vector2d polar(double d, double bearing) { return d * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)); }

// Circles that must not overlap: the robot's start and every body placed so far.
struct Occupancy {
  std::vector<std::pair<Eigen::Vector2d, double>> circles;
  bool free(const Eigen::Vector2d& c, double r, double margin) const {
    for (const auto& [o, ro] : circles) {
      if ((c - o).norm() < r + ro + margin) return false;
    }
    return true;
  }
  void add(const Eigen::Vector2d& c, double r) { circles.emplace_back(c, r); }
};

// Where the target stands: the support's kind, the distance and bearing per category and variant.
void placeSupport(const RoomParams& p, Draw& draw, RoomScene& room) {
  const double lo = p.distance_m.x(), hi = p.distance_m.y();
  double d = draw.uniform(lo, hi), bearing = draw.uniform(-M_PI / 2, M_PI / 2);
  switch (room.category) {
    case RoomCategory::Open: {
      const int v = draw.integer(0, 2);
      room.variant = v == 0 ? "near" : v == 1 ? "far" : "behind";
      const double mid = 0.5 * (lo + hi);
      d = v == 0 ? draw.uniform(lo, mid) : v == 1 ? draw.uniform(mid, hi) : draw.uniform(lo, hi);
      bearing = v == 2 ? draw.sign() * draw.uniform(2 * M_PI / 3, M_PI) : draw.uniform(-M_PI / 3, M_PI / 3);
      break;
    }
    case RoomCategory::Obstacle:
      d = draw.uniform(std::max(lo, kObstacleDistance), std::max(hi, kObstacleDistance));  // room between
      bearing = draw.uniform(-M_PI / 4, M_PI / 4);
      break;
    default: break;
  }
  const bool table = room.category == RoomCategory::Clutter || room.category == RoomCategory::Distractor ||
                     (room.category != RoomCategory::Lying && draw.chance(0.25));
  const Eigen::Vector2d xy = polar(d, bearing);
  room.target_yaw = draw.uniform(-M_PI, M_PI);
  if (table) {
    // The long side faces the robot, the target 0.12 m in from its near edge, somewhere along it.
    const double yaw = bearing + M_PI / 2, u = draw.uniform(-0.3, 0.3);
    const Eigen::Vector2d local(u, kTableHalf.y() - 0.12);
    const Eigen::Vector2d centre = xy - Eigen::Rotation2Dd(yaw) * local;
    room.support = table075(Eigen::Vector3d(centre.x(), centre.y(), 0), yaw);
  } else {
    room.support = stool(Eigen::Vector3d(xy.x(), xy.y(), 0), draw.uniform(0.40, 0.80));
  }
  const double top = supportTop(room.support);
  room.target_lying = room.category == RoomCategory::Lying;
  const TargetSpec& t = p.target;
  const double up = room.target_lying ? (t.kind == TargetKind::Box ? 0.5 * t.size_m.y() : t.radius())
                                      : 0.5 * t.size_m.z();
  room.target_pos = Eigen::Vector3d(xy.x(), xy.y(), top + up + 0.002);  // 2 mm: it settles onto the support
}

// Between the robot and the target: 1-2 of a box, a chair, a wall segment and a person, each somewhere along the
// middle 30-70% of the way and up to 0.3 m aside. Throws when not even one fits.
void placeObstacles(Draw& draw, RoomScene& room, Occupancy& occ) {
  const Eigen::Vector2d target = room.target_pos.head<2>();
  const double d = target.norm(), bearing = std::atan2(target.y(), target.x());
  const Eigen::Vector2d aside(-std::sin(bearing), std::cos(bearing));
  const int n = draw.integer(1, 2);
  int placed = 0;
  for (int k = 0; k < kTries && placed < n; ++k) {
    const Eigen::Vector2d c = polar(draw.uniform(0.3, 0.7) * d, bearing) + draw.uniform(-0.3, 0.3) * aside;
    const Eigen::Vector3d at(c.x(), c.y(), 0);
    const std::string name = "obstacle" + std::to_string(placed + 1);
    const int kind = draw.integer(0, room.person.present ? 2 : 3);
    RoomBody b;
    if (kind == 0) {
      b = box(name, at, draw.uniform(-M_PI, M_PI),
              Eigen::Vector3d(draw.uniform(0.15, 0.5), draw.uniform(0.15, 0.5), draw.uniform(0.15, 0.5)));
    } else if (kind == 1) {
      b = chair(name, at, draw.uniform(-M_PI, M_PI));
    } else if (kind == 2) {
      b = wall(name, at, bearing + M_PI / 2 + draw.uniform(-0.35, 0.35), draw.uniform(0.5, 0.8), draw.uniform(1.0, 1.5));
    } else {
      b.kind = "person";
      b.footprint_m = 0.3;
    }
    // The target keeps a 0.9 m apron on the robot's side: the base must stand there to grasp.
    if ((c - target).norm() < b.footprint_m + 0.9 || !occ.free(c, b.footprint_m, 0.1)) continue;
    occ.add(c, b.footprint_m);
    ++placed;
    if (b.kind == "person") {
      room.person = {true, c, bearing + M_PI};  // facing the robot (the scene's person2)
      continue;
    }
    b.role = "obstacle";
    room.bodies.push_back(b);
  }
  if (placed == 0) throw std::runtime_error("scene: no free place for an obstacle between the robot and the target");
}

// On the table, away from the target and from each other: 2-6 objects of other colours, or (distractor) one of
// the target's colour but another shape and 0-2 others.
void placeTableObjects(const RoomParams& p, Draw& draw, RoomScene& room) {
  const bool distractor = room.category == RoomCategory::Distractor;
  if (room.support.kind != "table" || (!distractor && room.category != RoomCategory::Clutter)) return;
  const int n = distractor ? draw.integer(1, 3) : draw.integer(2, 6);
  const Eigen::Rotation2Dd R(room.support.yaw);
  const Eigen::Vector2d centre = room.support.pos.head<2>();
  std::vector<std::pair<Eigen::Vector2d, double>> taken = {{room.target_pos.head<2>(), p.target.radius() + 0.02}};
  for (int i = 0; i < n; ++i) {
    const bool same_colour = distractor && i == 0;
    RoomBody b = same_colour ? distractorOf(p.target, "distractor1") : tableObject(draw.integer(0, 2), i, draw.integer(0, 5));
    b.role = same_colour ? "distractor" : "clutter";
    const double min_gap = same_colour ? 0.25 : 0.06;
    for (int k = 0; k < kTries; ++k) {
      const Eigen::Vector2d local(draw.uniform(-kTableHalf.x() + 0.08, kTableHalf.x() - 0.08),
                                  draw.uniform(-kTableHalf.y() + 0.08, kTableHalf.y() - 0.08));
      const Eigen::Vector2d c = centre + R * local;
      bool ok = true;
      for (const auto& [o, r] : taken) ok = ok && (c - o).norm() > r + b.footprint_m + min_gap;
      if (!ok) continue;
      taken.emplace_back(c, b.footprint_m);
      b.pos = Eigen::Vector3d(c.x(), c.y(), supportTop(room.support) + objectHalfHeight(b) + 0.002);
      b.yaw = draw.uniform(-M_PI, M_PI);
      room.bodies.push_back(b);
      break;
    }
  }
}

void drawLight(Draw& draw, RoomScene& room) {
  RoomLight& l = room.light;
  if (room.category != RoomCategory::Light) {
    l.intensity = draw.uniform(0.85, 1.15);
    return;
  }
  l.intensity = draw.chance(0.5) ? draw.uniform(0.3, 0.6) : draw.uniform(1.2, 1.5);
  const int tint = draw.integer(0, 2);
  l.tint_name = tint == 0 ? "warm" : tint == 1 ? "cool" : "neutral";
  l.tint = tint == 0 ? Eigen::Vector3d(1.0, 0.85, 0.65) : tint == 1 ? Eigen::Vector3d(0.75, 0.88, 1.0)
                     : Eigen::Vector3d::Ones();
  const double elevation = draw.uniform(M_PI / 6, 4 * M_PI / 9), azimuth = draw.uniform(-M_PI, M_PI);
  l.dir = -Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                           std::sin(elevation));
  room.variant = std::string(l.intensity < 1 ? "dim" : "bright") + "-" + l.tint_name;
}

}  // namespace

RoomScene generateRoom(const RoomParams& p, unsigned seed) {
  Draw draw(seed);
  RoomScene room;
  room.seed = seed;
  room.target = p.target;
  room.category = p.any_category ? kRoomCategories[draw.integer(0, 5)] : p.category;
  Occupancy occ;
  occ.add(Eigen::Vector2d::Zero(), p.start_clearance_m);
  bool placed = false;
  for (int k = 0; k < kTries && !placed; ++k) {
    placeSupport(p, draw, room);
    placed = occ.free(room.support.pos.head<2>(), room.support.footprint_m, 0.05) &&
             std::fabs(room.support.pos.x()) < 5.0 && std::fabs(room.support.pos.y()) < 5.0;
  }
  if (!placed) throw std::runtime_error("scene: no free place for the target's support");
  occ.add(room.support.pos.head<2>(), room.support.footprint_m);
  if (room.category == RoomCategory::Obstacle) placeObstacles(draw, room, occ);
  placeTableObjects(p, draw, room);
  drawLight(draw, room);
  room.name = std::string(toString(room.category)) + "-" + std::to_string(seed);
  if (room.variant.empty()) room.variant = room.support.kind;
  return room;
}

}  // namespace sag::sim
