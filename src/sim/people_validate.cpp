// People::validate: every script and throw checked against the scene before the run (errors name the key).
#include "sim/people.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/config.h"
#include "robot/model/robot_layout.h"
#include "sim/object_mover.h"
#include "sim/people_detail.h"

namespace sag::sim {

using namespace people_detail;

void People::validate(const mjModel* m) {
  for (int i = 0; i < numPeople(); ++i) {
    bindPerson(m, i);
    checkScript(i);
    bindPushes(m, i);
  }
  findInitialHolder();
  planThrows(m);
  checkHandUse();
}

// A person's bodies and weld in the scene, and the weld's lag.
void People::bindPerson(const mjModel* m, int i) {
  const PersonScript& s = scripts_[i];
  Runtime& r = rt_[i];
  const std::string who = "person '" + s.name + "': ";
  if (s.name.empty()) throw InputError("people[" + std::to_string(i) + "].name: empty");
  for (int j = 0; j < i; ++j)
    if (scripts_[j].name == s.name) throw InputError(who + "name: given twice");
  const auto mocap = [&](const std::string& body, bool required) {
    const int b = mj_name2id(m, mjOBJ_BODY, body.c_str());
    if (b < 0) {
      if (!required) return -1;
      throw InputError(who + "name: the scene has no body '" + body + "'");
    }
    if (m->body_mocapid[b] < 0) throw InputError(who + "name: the body '" + body + "' is not a mocap body");
    return b;
  };
  r.body_id = mocap(s.name, true);
  r.body_mocap = m->body_mocapid[r.body_id];
  r.hand_body = mocap(s.name + "_hand", true);
  r.hand_mocap = m->body_mocapid[r.hand_body];
  const int arm = mocap(s.name + "_arm", false);
  if (arm >= 0 && m->body_geomnum[arm] >= 1 && m->geom_type[m->body_geomadr[arm]] == mjGEOM_CAPSULE) {
    r.arm_mocap = m->body_mocapid[arm];
    r.arm_geom = m->body_geomadr[arm];
  }
  const std::string weld = "hold_" + s.name;
  r.weld = mj_name2id(m, mjOBJ_EQUALITY, weld.c_str());
  if (r.weld < 0) throw InputError(who + "name: the scene has no weld '" + weld + "'");
  if (m->eq_type[r.weld] != mjEQ_WELD || m->eq_obj1id[r.weld] != r.hand_body ||
      m->eq_obj2id[r.weld] != object_body_) {
    throw InputError(who + "name: the equality '" + weld + "' is not a weld with body1 = '" + s.name +
                     "_hand' and body2 = the object");
  }

  // The weld's lag (people.h): bottle acceleration -imp B v - K imp^2 e, imp = dmax.
  const mjtNum* ref = m->eq_solref + mjNREF * r.weld;
  const mjtNum* imp = m->eq_solimp + mjNIMP * r.weld;
  const double dmax = std::clamp(static_cast<double>(imp[1]), mjMINIMP, mjMAXIMP);
  double B, K;
  if (ref[0] > 0) {
    double tc = ref[0];
    if (!(m->opt.disableflags & mjDSBL_REFSAFE)) tc = std::max(tc, 2 * m->opt.timestep);
    B = 2 / (dmax * tc);
    K = 1 / (dmax * dmax * tc * tc * ref[1] * ref[1]);
  } else {
    K = -ref[0] / (dmax * dmax);
    B = -ref[1] / dmax;
  }
  r.lag_c1 = (B * dmax) / (K * dmax * dmax);
  r.lag_c2 = 1 / (K * dmax * dmax);
}

// A person's waypoints (in increasing time, finite) and catching parameters.
void People::checkScript(int i) const {
  const PersonScript& s = scripts_[i];
  const std::string who = "person '" + s.name + "': ";
  if (s.body.empty()) throw InputError(who + "body: needs at least one waypoint");
  for (size_t k = 0; k < s.body.size(); ++k) {
    const BodyWaypoint& w = s.body[k];
    const std::string f = who + "body[" + std::to_string(k) + "]";
    if (!std::isfinite(w.t_s) || !std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.yaw))
      throw InputError(f + ": a value is not finite");
    if (k > 0 && !(w.t_s > s.body[k - 1].t_s))
      throw InputError(f + ".t_s: " + num(w.t_s) + " s is not after the previous waypoint's " +
                       num(s.body[k - 1].t_s) + " s (waypoints in increasing time)");
  }
  if (s.hand.empty()) throw InputError(who + "hand: needs at least one waypoint");
  for (size_t k = 0; k < s.hand.size(); ++k) {
    const HandWaypoint& w = s.hand[k];
    const std::string f = who + "hand[" + std::to_string(k) + "]";
    if (!std::isfinite(w.t_s) || !finite3(w.pos)) throw InputError(f + ": a value is not finite");
    if (k > 0 && !(w.t_s > s.hand[k - 1].t_s))
      throw InputError(f + ".t_s: " + num(w.t_s) + " s is not after the previous waypoint's " +
                       num(s.hand[k - 1].t_s) + " s (waypoints in increasing time)");
  }
  if (!(s.catch_radius_m > 0) || !std::isfinite(s.catch_radius_m))
    throw InputError(who + "catch_radius_m: expected a finite value > 0");
  if (!(s.catch_reach_m >= 0) || !std::isfinite(s.catch_reach_m))
    throw InputError(who + "catch_reach_m: expected a finite value >= 0");
  if (!(s.catch_speed_mps > 0) || !std::isfinite(s.catch_speed_mps))
    throw InputError(who + "catch_speed_mps: expected a finite value > 0");
  if (!finite3(s.grip_offset)) throw InputError(who + "grip_offset: a value is not finite");
}

// A person's pushes: their sites in the scene, their values, one at a time.
void People::bindPushes(const mjModel* m, int i) {
  const PersonScript& s = scripts_[i];
  Runtime& r = rt_[i];
  const std::string who = "person '" + s.name + "': ";
  double busy_until = -1e300;
  for (size_t k = 0; k < s.pushes.size(); ++k) {
    const SpringPush& p = s.pushes[k];
    const std::string f = who + "pushes[" + std::to_string(k) + "]";
    const int site = mj_name2id(m, mjOBJ_SITE, p.site.c_str());
    if (site < 0) throw InputError(f + ".site: the scene has no site '" + p.site + "'");
    const int root = m->body_rootid[m->site_bodyid[site]];
    if (root == 0 || m->body_weldid[m->site_bodyid[site]] == 0)
      throw InputError(f + ".site: '" + p.site + "' is on a static body (nothing to push)");
    r.push_site.push_back(site);
    r.push_root.push_back(root);
    if (!std::isfinite(p.start_s) || !finite3(p.move_base) || !std::isfinite(p.move_s) ||
        !std::isfinite(p.hold_s) || !std::isfinite(p.reach_s) || !std::isfinite(p.stiffness) ||
        !std::isfinite(p.damping))
      throw InputError(f + ": a value is not finite");
    if (!(p.move_s > 0)) throw InputError(f + ".move_s: expected > 0");
    if (!(p.hold_s >= 0)) throw InputError(f + ".hold_s: expected >= 0");
    if (!(p.reach_s > 0)) throw InputError(f + ".reach_s: expected > 0");
    if (!(p.stiffness >= 0)) throw InputError(f + ".stiffness: expected >= 0");
    if (!(p.damping >= 0)) throw InputError(f + ".damping: expected >= 0");
    if (p.start_s - p.reach_s < busy_until - kTimeEps)
      throw InputError(f + ".start_s: its reach starts at " + num(p.start_s - p.reach_s) +
                       " s, before the previous push has let go and returned (" + num(busy_until) +
                       " s): pushes of one person may not overlap");
    busy_until = p.start_s + p.move_s + p.hold_s + p.reach_s;
  }
}

void People::findInitialHolder() {
  // Who holds the bottle at t = 0.
  for (int i = 0; i < numPeople(); ++i) {
    if (!scripts_[i].holds_object) continue;
    if (initial_holder_ >= 0)
      throw InputError("person '" + scripts_[i].name + "': holds_object: '" + scripts_[initial_holder_].name +
                       "' already holds the bottle at t = 0");
    initial_holder_ = i;
  }
}

void People::planThrows(const mjModel* m) {
  // Throws: in order, each from the person who will hold the bottle by then; the plan.
  int holder = initial_holder_;
  double prev_arrival = -1e300;
  const double g = gravity_.norm();
  throws_.resize(throw_specs_.size());
  for (size_t k = 0; k < throw_specs_.size(); ++k) {
    const Throw& th = throw_specs_[k];
    ThrowRecord& rec = throws_[k];
    const std::string f = "throws[" + std::to_string(k) + "]";
    rec.from = personIndex(th.from);
    rec.to = personIndex(th.to);
    if (rec.from < 0) throw InputError(f + ".from: no person '" + th.from + "' in the scripts");
    if (rec.to < 0) throw InputError(f + ".to: no person '" + th.to + "' in the scripts");
    if (rec.from == rec.to) throw InputError(f + ".to: '" + th.to + "' is also the thrower");
    if (!std::isfinite(th.start_s) || !std::isfinite(th.apex_m) || !std::isfinite(th.speed_scale) ||
        !std::isfinite(th.windup_s) || !std::isfinite(th.prep_s) || !finite3(th.aim_offset))
      throw InputError(f + ": a value is not finite");
    if (!(th.apex_m > 0)) throw InputError(f + ".apex_m: expected > 0");
    if (!(th.speed_scale > 0)) throw InputError(f + ".speed_scale: expected > 0");
    if (!(th.windup_s > 0)) throw InputError(f + ".windup_s: expected > 0");
    if (!(th.prep_s > 0)) throw InputError(f + ".prep_s: expected > 0");
    if (th.start_s - th.prep_s < -kTimeEps)
      throw InputError(f + ".start_s: the prep would start at " + num(th.start_s - th.prep_s) +
                       " s, before t = 0 (start_s >= prep_s)");
    if (!(g > 0)) throw InputError(f + ": the scene has no gravity to throw in");
    if (th.start_s - th.prep_s < prev_arrival + kThrowGapS - kTimeEps)
      throw InputError(f + ".start_s: its prep starts at " + num(th.start_s - th.prep_s) +
                       " s, less than " + num(kThrowGapS) + " s after the previous throw arrives (" +
                       num(prev_arrival) + " s): throws in order, one at a time");
    if (holder != rec.from)
      throw InputError(f + ".from: '" + th.from + "' will not hold the bottle at " +
                       num(th.start_s - th.prep_s) + " s (" +
                       (holder < 0 ? std::string("nobody does") : "'" + scripts_[holder].name + "' does") + ")");
    rec.t_prep = th.start_s - th.prep_s;
    rec.t_start = th.start_s;
    rec.t_release = th.start_s + th.windup_s;
    rec.flight_s = std::sqrt(8 * th.apex_m / g) / th.speed_scale;
    rec.t_arrival = rec.t_release + rec.flight_s;
    Vector3d vel;
    scriptHand(rec.from, rec.t_release, rec.release_pos, vel);
    scriptHand(rec.to, rec.t_arrival, rec.target, vel);
    rec.target += th.aim_offset;
    rec.release_vel = (rec.target - rec.release_pos) / rec.flight_s - 0.5 * gravity_ * rec.flight_s;
    rec.windup_start = rec.release_pos - 0.5 * th.windup_s * rec.release_vel;
    // The bottle's wind-up path must clear the thrower's own figure.
    const Vector3d a = rec.release_vel / th.windup_s;
    double worst = 1e9, worst_t = 0;
    int worst_geom = -1;
    constexpr int kPathSamples = 25;
    for (int n = 0; n <= kPathSamples; ++n) {
      const double u = th.windup_s * n / kPathSamples;
      int geom = -1;
      const double c = figureClearance(m, rec.from, rec.t_start + u, rec.windup_start + 0.5 * u * u * a, &geom);
      if (c < worst) {
        worst = c;
        worst_t = rec.t_start + u;
        worst_geom = geom;
      }
    }
    if (worst < 0) {
      const char* gname = worst_geom >= 0 ? mj_id2name(m, mjOBJ_GEOM, worst_geom) : nullptr;
      throw InputError(f + ": the bottle's wind-up path passes through the thrower's own figure (geom '" +
                       (gname ? gname : "?") + "', " + num(-1000 * worst) + " mm deep at " + num(worst_t) +
                       " s): script the hand of '" + th.from + "' farther from the body (e.g. hand y <= -0.20 m)" +
                       " or turn the person");
    }
    prev_arrival = rec.t_arrival;
    holder = th.caught ? rec.to : -1;
  }
}

void People::checkHandUse() const {
  // A person's hand does one thing at a time: pushes vs. throws and catches.
  for (int i = 0; i < numPeople(); ++i) {
    const PersonScript& s = scripts_[i];
    for (size_t p = 0; p < s.pushes.size(); ++p) {
      const SpringPush& push = s.pushes[p];
      const double a0 = push.start_s - push.reach_s, a1 = push.start_s + push.move_s + push.hold_s + push.reach_s;
      for (size_t k = 0; k < throws_.size(); ++k) {
        const ThrowRecord& rec = throws_[k];
        double b0 = 0, b1 = -1;
        if (rec.from == i) {
          b0 = rec.t_prep;
          b1 = rec.t_release + throw_specs_[k].windup_s + kReturnS;
        } else if (rec.to == i && throw_specs_[k].caught) {
          b0 = rec.t_release;
          b1 = rec.t_arrival + kCatchWindowS;
        }
        if (b1 > b0 && a0 < b1 - kTimeEps && b0 < a1 - kTimeEps)
          throw InputError("person '" + s.name + "': pushes[" + std::to_string(p) + "].start_s: the push (" +
                           num(a0) + "-" + num(a1) + " s) overlaps throws[" + std::to_string(k) + "] (" +
                           num(b0) + "-" + num(b1) + " s), which needs the same hand");
      }
    }
  }
}

}  // namespace sag::sim
