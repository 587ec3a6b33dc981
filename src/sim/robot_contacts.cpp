#include "sim/robot_contacts.h"

#include <string>

namespace sag::sim {

namespace {

bool inSubtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == root) return true;
  }
  return root == 0;
}

bool startsWith(const char* s, const char* prefix) { return s && std::string(s).rfind(prefix, 0) == 0; }

}  // namespace

ContactClasses::ContactClasses(const mjModel* m, int trunk_body, int finger_body)
    : geom_class_(static_cast<size_t>(m->ngeom), kOther), geom_body_(static_cast<size_t>(m->ngeom), 0) {
  const int gripper = finger_body > 0 ? m->body_parentid[finger_body] : -1;
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    const char* body = mj_id2name(m, mjOBJ_BODY, b);
    const char* geom = mj_id2name(m, mjOBJ_GEOM, g);
    unsigned char c = kOther;
    if (inSubtree(m, b, trunk_body)) {
      c = gripper > 0 && inSubtree(m, b, gripper) ? kOther : kRobot;
    } else if (b == 0) {
      c = startsWith(geom, "floor") ? kOther : kObstacle;  // the room's walls
    } else if (startsWith(body, "clutter") || (startsWith(body, "distractor") && std::string(body) != "distractor")) {
      c = kClutter;  // the objects on a table (the arena's blue crate "distractor" is furniture)
    } else if (m->body_mocapid[b] >= 0) {
      // The people's figures (their hands and arms are collision-free); the carrier is a hand too.
      c = startsWith(body, "person") && std::string(body).find('_') == std::string::npos ? kObstacle : kOther;
    } else if (startsWith(body, "bottle")) {
      c = kOther;  // the target: the robot's to touch
    } else {
      c = kObstacle;  // stools, the table, boxes, chairs, wall segments, the crate
    }
    geom_class_[static_cast<size_t>(g)] = c;
    geom_body_[static_cast<size_t>(g)] = b;
  }
}

RobotContacts ContactClasses::count(const mjData* d) const {
  RobotContacts out;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& con = d->contact[i];
    const unsigned char a = geom_class_[static_cast<size_t>(con.geom1)], b = geom_class_[static_cast<size_t>(con.geom2)];
    if (a != kRobot && b != kRobot) continue;
    const unsigned char other = a == kRobot ? b : a;
    if (other == kClutter) ++out.clutter;
    if (other != kObstacle) continue;
    if (out.obstacle++ == 0) {
      out.robot_body = geom_body_[static_cast<size_t>(a == kRobot ? con.geom1 : con.geom2)];
      out.other_body = geom_body_[static_cast<size_t>(a == kRobot ? con.geom2 : con.geom1)];
    }
  }
  return out;
}

}  // namespace sag::sim
