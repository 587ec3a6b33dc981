#include "sim/room/room_furniture.h"

#include <array>
#include <cmath>

namespace sag::sim {

namespace {

const Eigen::Vector4d kWood = {0.55, 0.36, 0.20, 1}, kGreyBox = {0.62, 0.58, 0.50, 1}, kWall = {0.80, 0.78, 0.72, 1};
// Red, green, yellow, white, orange, brown: hues far from the target's blue.
const std::array<Eigen::Vector4d, 6> kPalette = {Eigen::Vector4d(0.80, 0.12, 0.10, 1), Eigen::Vector4d(0.15, 0.60, 0.20, 1),
                                                 Eigen::Vector4d(0.90, 0.80, 0.15, 1), Eigen::Vector4d(0.92, 0.92, 0.90, 1),
                                                 Eigen::Vector4d(0.90, 0.45, 0.10, 1), Eigen::Vector4d(0.45, 0.28, 0.15, 1)};

RoomGeom boxGeom(const Eigen::Vector3d& pos, const Eigen::Vector3d& half, const Eigen::Vector4d& rgba) {
  return {RoomGeom::Type::Box, pos, half, rgba};
}
RoomGeom cylGeom(const Eigen::Vector3d& pos, double r, double half_h, const Eigen::Vector4d& rgba) {
  return {RoomGeom::Type::Cylinder, pos, Eigen::Vector3d(r, 0, half_h), rgba};
}

RoomBody body(const std::string& name, const std::string& kind, const Eigen::Vector3d& at, double yaw, double footprint) {
  RoomBody b;
  b.name = name;
  b.kind = kind;
  b.pos = at;
  b.yaw = yaw;
  b.footprint_m = footprint;
  return b;
}

}  // namespace

RoomBody stool(const Eigen::Vector3d& at, double h) {
  RoomBody b = body("stool", "stool", at, 0, 0.20);
  b.role = "support";
  b.geoms.push_back(cylGeom({0, 0, h - 0.015}, 0.17, 0.015, kWood));
  const double leg = 0.5 * (h - 0.03);
  for (const auto& xy : {Eigen::Vector2d(0.11, 0), Eigen::Vector2d(-0.055, 0.095), Eigen::Vector2d(-0.055, -0.095)}) {
    b.geoms.push_back(cylGeom({xy.x(), xy.y(), leg}, 0.015, leg, kWood));
  }
  return b;
}

RoomBody table075(const Eigen::Vector3d& at, double yaw) {
  RoomBody b = body("stool", "table", at, yaw, kTableHalf.norm());
  b.role = "support";
  b.geoms.push_back(boxGeom({0, 0, kTableTop - 0.015}, {kTableHalf.x(), kTableHalf.y(), 0.015}, kWood));
  const double leg = 0.5 * (kTableTop - 0.03);
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      b.geoms.push_back(boxGeom({sx * (kTableHalf.x() - 0.05), sy * (kTableHalf.y() - 0.05), leg}, {0.025, 0.025, leg}, kWood));
    }
  }
  return b;
}

double supportTop(const RoomBody& s) { return s.geoms.front().pos.z() + s.geoms.front().size.z(); }

RoomBody box(const std::string& name, const Eigen::Vector3d& at, double yaw, const Eigen::Vector3d& half) {
  RoomBody b = body(name, "box", at, yaw, half.head<2>().norm());
  b.geoms.push_back(boxGeom({0, 0, half.z()}, half, kGreyBox));
  return b;
}

RoomBody chair(const std::string& name, const Eigen::Vector3d& at, double yaw) {
  RoomBody b = body(name, "chair", at, yaw, 0.33);
  b.geoms.push_back(boxGeom({0, 0, 0.45}, {0.225, 0.225, 0.02}, kWood));     // the seat
  b.geoms.push_back(boxGeom({-0.21, 0, 0.70}, {0.015, 0.225, 0.23}, kWood));  // the back
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) b.geoms.push_back(boxGeom({sx * 0.2, sy * 0.2, 0.215}, {0.02, 0.02, 0.215}, kWood));
  }
  return b;
}

RoomBody wall(const std::string& name, const Eigen::Vector3d& at, double yaw, double half_length, double height) {
  RoomBody b = body(name, "wall", at, yaw, half_length);
  b.geoms.push_back(boxGeom({0, 0, 0.5 * height}, {half_length, 0.05, 0.5 * height}, kWall));
  return b;
}

RoomBody tableObject(int kind, int index, int colour) {
  const Eigen::Vector4d& rgba = kPalette[static_cast<size_t>(colour) % kPalette.size()];
  const std::string name = "clutter" + std::to_string(index + 1);
  RoomBody b;
  if (kind == 0) {
    b = body(name, "can", Eigen::Vector3d::Zero(), 0, 0.033);
    b.geoms.push_back(cylGeom(Eigen::Vector3d::Zero(), 0.033, 0.0575, rgba));
    b.mass_kg = 0.35;
  } else if (kind == 1) {
    b = body(name, "box", Eigen::Vector3d::Zero(), 0, 0.08);
    b.geoms.push_back(boxGeom(Eigen::Vector3d::Zero(), {0.06, 0.04, 0.07}, rgba));
    b.mass_kg = 0.25;
  } else {
    b = body(name, "cup", Eigen::Vector3d::Zero(), 0, 0.04);
    b.geoms.push_back(cylGeom(Eigen::Vector3d::Zero(), 0.04, 0.05, rgba));
    b.mass_kg = 0.20;
  }
  b.free = true;
  return b;
}

RoomBody distractorOf(const TargetSpec& t, const std::string& name) {
  RoomBody b;
  if (t.kind == TargetKind::Box) {
    b = body(name, "cylinder", Eigen::Vector3d::Zero(), 0, 0.033);
    b.geoms.push_back(cylGeom(Eigen::Vector3d::Zero(), 0.033, 0.10, t.rgba));
  } else {
    b = body(name, "box", Eigen::Vector3d::Zero(), 0, 0.09);
    b.geoms.push_back(boxGeom(Eigen::Vector3d::Zero(), {0.075, 0.05, 0.06}, t.rgba));
  }
  b.free = true;
  b.mass_kg = 0.3;
  return b;
}

double objectHalfHeight(const RoomBody& b) { return b.geoms.front().size.z(); }

std::vector<RoomGeom> targetGeoms(const TargetSpec& t) {
  if (t.kind == TargetKind::Box) return {boxGeom(Eigen::Vector3d::Zero(), 0.5 * t.size_m, t.rgba)};
  return {cylGeom(Eigen::Vector3d::Zero(), t.radius(), 0.5 * t.size_m.z(), t.rgba)};
}

}  // namespace sag::sim
