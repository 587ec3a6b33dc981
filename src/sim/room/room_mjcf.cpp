#include "sim/room/room_mjcf.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <tinyxml2.h>

#include "common/config.h"
#include "sim/room/room_furniture.h"

namespace sag::sim {

namespace {

using tinyxml2::XMLElement;

std::string vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream o;
  o.precision(6);
  for (int i = 0; i < v.size(); ++i) o << (i ? " " : "") << v[i];
  return o.str();
}

// MJCF's quat: w x y z. Upright, or lying: turned 90 deg about x first (its axis then along the body's y).
std::string quatOf(double yaw, bool lying) {
  Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  if (lying) q = q * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX());
  return vec(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

XMLElement* child(XMLElement* parent, const char* tag, const char* name) {
  for (XMLElement* e = parent->FirstChildElement(tag); e; e = e->NextSiblingElement(tag)) {
    const char* n = e->Attribute("name");
    if (n && std::string(n) == name) return e;
  }
  return nullptr;
}

void addGeoms(tinyxml2::XMLDocument& doc, XMLElement* body, const std::string& name, const std::vector<RoomGeom>& geoms,
              double mass_kg) {
  for (size_t i = 0; i < geoms.size(); ++i) {
    const RoomGeom& g = geoms[i];
    XMLElement* e = doc.NewElement("geom");
    e->SetAttribute("name", (i == 0 ? name : name + "_" + std::to_string(i)).c_str());
    const bool box = g.type == RoomGeom::Type::Box;
    e->SetAttribute("type", box ? "box" : "cylinder");
    e->SetAttribute("pos", vec(g.pos).c_str());
    e->SetAttribute("size", box ? vec(g.size).c_str() : vec(Eigen::Vector2d(g.size.x(), g.size.z())).c_str());
    e->SetAttribute("rgba", vec(g.rgba).c_str());
    if (mass_kg > 0) e->SetAttribute("mass", mass_kg / static_cast<double>(geoms.size()));
    body->InsertEndChild(e);
  }
}

void clearGeoms(XMLElement* body) {
  while (XMLElement* g = body->FirstChildElement("geom")) body->DeleteChild(g);
}

void writeTarget(tinyxml2::XMLDocument& doc, XMLElement* bottle, const RoomScene& room) {
  const TargetSpec& t = room.target;
  bottle->SetAttribute("pos", vec(room.target_pos).c_str());
  bottle->SetAttribute("quat", quatOf(room.target_yaw, room.target_lying).c_str());
  clearGeoms(bottle);
  // Its inertia as a solid of its shape and mass (the joint and the rest of the arena's bottle body are kept).
  const Eigen::Vector3d s = t.size_m;
  Eigen::Vector3d I;
  if (t.kind == TargetKind::Box) {
    I = t.mass_kg / 12 * Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(), s.x() * s.x() + s.y() * s.y());
  } else {
    const double r = t.radius(), h = s.z();
    I = Eigen::Vector3d(t.mass_kg * (3 * r * r + h * h) / 12, t.mass_kg * (3 * r * r + h * h) / 12, t.mass_kg * r * r / 2);
  }
  if (XMLElement* in = bottle->FirstChildElement("inertial")) {
    in->SetAttribute("mass", t.mass_kg);
    in->SetAttribute("diaginertia", vec(I).c_str());
  }
  addGeoms(doc, bottle, "bottle_body", targetGeoms(t), 0);
  XMLElement* g = bottle->FirstChildElement("geom");
  g->SetAttribute("friction", "0.8 0.01 0.0001");
}

void writeBody(tinyxml2::XMLDocument& doc, XMLElement* world, const RoomBody& b) {
  XMLElement* e = doc.NewElement("body");
  e->SetAttribute("name", b.name.c_str());
  e->SetAttribute("pos", vec(b.pos).c_str());
  e->SetAttribute("quat", quatOf(b.yaw, false).c_str());
  if (b.free) e->InsertEndChild(doc.NewElement("freejoint"));
  addGeoms(doc, e, b.name, b.geoms, b.free ? b.mass_kg : 0);
  world->InsertEndChild(e);
}

void writeLight(XMLElement* root, XMLElement* world, const RoomLight& l) {
  XMLElement* sun = child(world, "light", "sun");
  if (!sun) throw InputError("the arena has no light 'sun'");
  sun->SetAttribute("diffuse", vec(0.6 * l.intensity * l.tint).c_str());
  sun->SetAttribute("dir", vec(l.dir).c_str());
  if (XMLElement* visual = root->FirstChildElement("visual")) {
    if (XMLElement* head = visual->FirstChildElement("headlight")) {
      head->SetAttribute("ambient", vec(0.35 * l.intensity * l.tint).c_str());
      head->SetAttribute("diffuse", vec(0.5 * l.intensity * l.tint).c_str());
    }
  }
}

}  // namespace

std::string roomSceneFolder() { return (std::filesystem::temp_directory_path() / "sag-scenes").string(); }

std::string roomMjcf(const RoomScene& room, const std::string& arena_path, const std::string& folder) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(arena_path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw InputError(arena_path + ": not an MJCF file (" + doc.ErrorStr() + ")");
  }
  XMLElement* root = doc.FirstChildElement("mujoco");
  XMLElement* world = root ? root->FirstChildElement("worldbody") : nullptr;
  if (!world) throw InputError(arena_path + ": no <mujoco><worldbody>");
  const std::filesystem::path dir = std::filesystem::absolute(arena_path).parent_path();
  for (XMLElement* inc = root->FirstChildElement("include"); inc; inc = inc->NextSiblingElement("include")) {
    if (const char* f = inc->Attribute("file")) {
      const auto rel = std::filesystem::absolute(dir / f).lexically_normal().lexically_relative(
          std::filesystem::absolute(folder).lexically_normal());
      inc->SetAttribute("file", rel.c_str());
    }
  }
  XMLElement* stool = child(world, "body", "stool");
  XMLElement* bottle = child(world, "body", "bottle");
  if (!stool || !bottle) throw InputError(arena_path + ": the room needs the arena's bodies 'stool' and 'bottle'");
  stool->SetAttribute("pos", vec(room.support.pos).c_str());
  stool->SetAttribute("quat", quatOf(room.support.yaw, false).c_str());
  clearGeoms(stool);
  addGeoms(doc, stool, "stool_seat", room.support.geoms, 0);
  writeTarget(doc, bottle, room);
  for (const RoomBody& b : room.bodies) writeBody(doc, world, b);
  writeLight(root, world, room.light);
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return std::string("<!-- sag room ") + room.name + " (" + room.variant + "), generated from " + arena_path +
         " -->\n" + out.CStr();
}

std::string writeRoomScene(const std::string& text, const std::string& folder) {
  unsigned long long h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char name[40];
  std::snprintf(name, sizeof(name), "room-%016llx.xml", h);
  const std::filesystem::path dir(folder);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  const std::filesystem::path tmp = dir / (std::string(name) + "." + std::to_string(getpid()));
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) throw InputError(tmp.string() + ": cannot write the room's scene");
  }
  std::filesystem::rename(tmp, path);
  return path.string();
}

}  // namespace sag::sim
