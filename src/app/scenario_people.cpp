// The people of a scenario (keys people, person_push.*, throws.*): YAML to sim::PersonScript / sim::Throw.
// Every error names the file (or --set), the key with its list index and what was expected.
#include <cmath>
#include <set>

#include "app/scenario.h"

namespace sag::app {

namespace {

[[noreturn]] void bad(const std::string& where, const std::string& expected) {
  throw InputError(where + ": expected " + expected);
}

double number(const YAML::Node& n, const std::string& where, const char* field) {
  if (!n[field]) bad(where, std::string("a field '") + field + "'");
  double v = 0;
  try {
    v = n[field].as<double>();
  } catch (const YAML::Exception&) {
    bad(where + "." + field, "a number");
  }
  if (!std::isfinite(v)) bad(where + "." + field, "a finite number");
  return v;
}

Eigen::Vector3d vector3(const YAML::Node& n, const std::string& where, const char* field) {
  if (!n[field]) bad(where, std::string("a field '") + field + "' [x, y, z]");
  std::vector<double> v;
  try {
    v = n[field].as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    bad(where + "." + field, "a list of 3 numbers");
  }
  if (v.size() != 3) bad(where + "." + field, "a list of 3 numbers");
  const Eigen::Vector3d out(v[0], v[1], v[2]);
  if (!out.allFinite()) bad(where + "." + field, "finite numbers");
  return out;
}

bool flag(const YAML::Node& n, const std::string& where, const char* field, bool fallback) {
  if (!n[field]) return fallback;
  try {
    return n[field].as<bool>();
  } catch (const YAML::Exception&) {
    bad(where + "." + field, "true or false");
  }
}

void onlyFields(const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed) {
  if (!n.IsMap()) bad(where, "a map");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) bad(where, "plain field names (one is a list or a mapping)");
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      bad(where, "only the fields " + list + " (unknown field '" + k + "')");
    }
  }
}

sim::SpringPush pushDefaults(const Config& c) {
  sim::SpringPush p;
  p.site = c.getString("person_push.site");
  p.move_s = c.getPositive("person_push.move_s");
  p.hold_s = c.getNonNegative("person_push.hold_s");
  p.reach_s = c.getPositive("person_push.reach_s");
  p.stiffness = c.getPositive("person_push.stiffness");
  p.damping = c.getNonNegative("person_push.damping");
  return p;
}

}  // namespace

void loadPeople(const Config& c, SimSetup& sim) {
  const std::string key = "people";
  const YAML::Node& node = c.getNode(key);
  if (!node.IsSequence()) bad(c.origin(key) + ": key 'people'", "a list of people (config/defaults.yaml)");
  const sim::SpringPush push0 = pushDefaults(c);
  const double distance = c.getNonNegative("person_push.distance_m");
  sim.people.clear();
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& n = node[i];
    const std::string where = c.origin(key) + ": key 'people[" + std::to_string(i) + "]'";
    onlyFields(n, where, {"name", "body", "hand", "holds_object", "catch_radius_m", "release_on_grasp", "pushes"});
    sim::PersonScript p;
    if (!n["name"] || !n["name"].IsScalar()) bad(where, "a field 'name' (person1 or person2: the scene's bodies)");
    p.name = n["name"].Scalar();
    const YAML::Node& body = n["body"];
    if (!body || !body.IsSequence() || body.size() == 0) bad(where + ".body", "a list of {t_s, x, y, yaw_deg}");
    for (size_t k = 0; k < body.size(); ++k) {
      const std::string w = where + ".body[" + std::to_string(k) + "]";
      onlyFields(body[k], w, {"t_s", "x", "y", "yaw_deg"});
      sim::BodyWaypoint b;
      b.t_s = number(body[k], w, "t_s");
      b.x = number(body[k], w, "x");
      b.y = number(body[k], w, "y");
      b.yaw = number(body[k], w, "yaw_deg") * M_PI / 180.0;
      p.body.push_back(b);
    }
    const YAML::Node& hand = n["hand"];
    if (!hand || !hand.IsSequence() || hand.size() == 0) bad(where + ".hand", "a list of {t_s, pos: [x, y, z]}");
    for (size_t k = 0; k < hand.size(); ++k) {
      const std::string w = where + ".hand[" + std::to_string(k) + "]";
      onlyFields(hand[k], w, {"t_s", "pos"});
      sim::HandWaypoint h;
      h.t_s = number(hand[k], w, "t_s");
      h.pos = vector3(hand[k], w, "pos");
      p.hand.push_back(h);
    }
    p.holds_object = flag(n, where, "holds_object", false);
    p.release_on_grasp = flag(n, where, "release_on_grasp", true);
    if (n["catch_radius_m"]) {
      p.catch_radius_m = number(n, where, "catch_radius_m");
      if (p.catch_radius_m <= 0) bad(where + ".catch_radius_m", "a radius > 0 [m]");
    }
    if (const YAML::Node& pushes = n["pushes"]) {
      if (!pushes.IsSequence()) bad(where + ".pushes", "a list of {start_s, move: [dx, dy, dz]}");
      for (size_t k = 0; k < pushes.size(); ++k) {
        const std::string w = where + ".pushes[" + std::to_string(k) + "]";
        onlyFields(pushes[k], w, {"start_s", "move"});
        sim::SpringPush sp = push0;
        sp.start_s = number(pushes[k], w, "start_s");
        const Eigen::Vector3d move = vector3(pushes[k], w, "move");
        if (distance > 0) {
          if (move.norm() < 1e-9) bad(w + ".move", "a non-zero direction");
          sp.move_base = distance * move.normalized();
        } else {
          sp.move_base = move;
        }
        p.pushes.push_back(sp);
      }
    }
    sim.people.push_back(p);
  }

  sim.throws.clear();
  const int count = c.getInt("throws.count");
  if (count < 0 || count > 100) {
    throw InputError(c.origin("throws.count") + ": key 'throws.count': expected an integer in 0..100, got " +
                     std::to_string(count));
  }
  // Every throws.* key is checked, thrown or not (a wrong type is an error, whatever the count).
  sim::Throw t0;
  t0.start_s = c.getNonNegative("throws.start_s");
  const double interval = c.getPositive("throws.interval_s");
  t0.from = c.getString("throws.from");
  t0.to = c.getString("throws.to");
  t0.apex_m = c.getPositive("throws.apex_m");
  t0.speed_scale = c.getPositive("throws.speed_scale");
  t0.windup_s = c.getPositive("throws.windup_s");
  t0.caught = c.getBool("throws.caught");
  if (t0.from == t0.to) {
    throw InputError(c.origin("throws.to") + ": key 'throws.to': expected another person than throws.from");
  }
  for (int k = 0; k < count; ++k) {
    sim::Throw t = t0;
    t.start_s = t0.start_s + k * interval;
    if (k % 2) std::swap(t.from, t.to);
    sim.throws.push_back(t);
  }
}

}  // namespace sag::app
