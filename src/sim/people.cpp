#include "sim/people.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/config.h"
#include "robot/model/robot_layout.h"
#include "sim/object_mover.h"

namespace sag::sim {

namespace {
using Eigen::Vector3d;

constexpr double kTimeEps = 1e-9;           // same tolerance as World's pushes and ObjectMover [s]
constexpr double kReturnS = 0.5;            // hand back to its script after a throw or a catch [s]
constexpr double kThrowGapS = 0.5;          // the next throw's prep starts >= this after the last arrival [s]
constexpr double kCatchWindowS = 1.0;       // a catcher's hand is busy until arrival + this (validation) [s]
constexpr double kMissAfterS = 2.0;         // neither caught nor on the floor this long after arrival: a miss [s]
constexpr double kMaxPredictionS = 3.0;     // horizon of the catcher's ballistic prediction [s]
const Vector3d kRightShoulder(0, -0.205, 1.34);  // the visual arm's root, person frame (scene_arena.xml) [m]

double minimumJerk(double tau) { return tau * tau * tau * (10 + tau * (-15 + 6 * tau)); }  // 0 -> 1
double minimumJerkRate(double tau) { return 30 * tau * tau * (1 - tau) * (1 - tau); }      // d/dtau

// The segment of waypoints w that holds t: k, tau in [0, 1) and its duration; false when t is before the first
// or after the last waypoint (then k is that waypoint).
template <class W>
bool segmentAt(const std::vector<W>& w, double t, int& k, double& tau, double& dur) {
  const int n = static_cast<int>(w.size());
  if (t <= w.front().t_s) {
    k = 0;
    return false;
  }
  if (t >= w.back().t_s) {
    k = n - 1;
    return false;
  }
  k = 0;
  while (k + 1 < n && w[k + 1].t_s <= t) ++k;
  dur = w[k + 1].t_s - w[k].t_s;
  tau = (t - w[k].t_s) / dur;
  return true;
}

Vector3d clampNorm(const Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vector3d(v * (max_norm / n)) : v;
}

void yawQuat(double yaw, mjtNum q[4]) {
  q[0] = std::cos(yaw / 2);
  q[1] = 0;
  q[2] = 0;
  q[3] = std::sin(yaw / 2);
}

Vector3d rotate(const mjtNum q[4], const Vector3d& v) {
  mjtNum in[3] = {v.x(), v.y(), v.z()}, out[3];
  mju_rotVecQuat(out, in, q);
  return {out[0], out[1], out[2]};
}

void write3(mjtNum* dst, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) dst[k] = v[k];
}
Vector3d read3(const mjtNum* src) { return {src[0], src[1], src[2]}; }

bool finite3(const Vector3d& v) { return v.allFinite(); }

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  return buf;
}
}  // namespace

const char* eventName(PeopleEventKind what) {
  switch (what) {
    case PeopleEventKind::kPushAttach: return "push_attach";
    case PeopleEventKind::kPushRelease: return "push_release";
    case PeopleEventKind::kThrowRelease: return "throw_release";
    case PeopleEventKind::kThrowSkipped: return "throw_skipped";
    case PeopleEventKind::kCatch: return "catch";
    case PeopleEventKind::kDrop: return "drop";
    case PeopleEventKind::kThrowMissed: return "throw_missed";
    case PeopleEventKind::kHandoverRelease: return "handover_release";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------------------
// Construction and validation

People::People(const mjModel* m, std::vector<PersonScript> people, std::vector<Throw> throws,
               const std::string& object_body)
    : scripts_(std::move(people)), throw_specs_(std::move(throws)) {
  object_body_ = mj_name2id(m, mjOBJ_BODY, object_body.c_str());
  if (object_body_ < 0) throw InputError("people: the scene has no object body '" + object_body + "'");
  const int jnt = m->body_jntadr[object_body_];
  if (jnt < 0 || m->jnt_type[jnt] != mjJNT_FREE) {
    throw InputError("people: the object body '" + object_body + "' has no free joint");
  }
  object_qpos_ = m->jnt_qposadr[jnt];
  object_dof_ = m->jnt_dofadr[jnt];
  object_geom0_ = m->body_geomadr[object_body_];
  object_ngeom_ = m->body_geomnum[object_body_];
  for (int g = object_geom0_; g < object_geom0_ + object_ngeom_; ++g) {
    if (!m->geom_contype[g] && !m->geom_conaffinity[g]) continue;
    const int type = m->geom_type[g];
    const bool axial = type == mjGEOM_CYLINDER || type == mjGEOM_CAPSULE;
    object_radius_ = std::max(object_radius_, axial ? m->geom_size[3 * g] : m->geom_rbound[g]);
    object_half_height_ = std::max(object_half_height_, axial ? m->geom_size[3 * g + 1] : 0.0);
  }
  for (int k = 0; k < 2; ++k) pad_geom_[k] = mj_name2id(m, mjOBJ_GEOM, std::string(kPadGeoms[k]).c_str());
  if (pad_geom_[0] < 0 || pad_geom_[1] < 0) pad_geom_ = {-1, -1};  // no gripper: no handover
  gravity_ = read3(m->opt.gravity);
  rt_.resize(scripts_.size());
  validate(m);
}

int People::personIndex(const std::string& name) const {
  for (int i = 0; i < numPeople(); ++i)
    if (scripts_[i].name == name) return i;
  return -1;
}

void People::validate(const mjModel* m) {
  // Each person: the scene's bodies and weld, the scripts.
  for (int i = 0; i < numPeople(); ++i) {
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

  // Who holds the bottle at t = 0.
  for (int i = 0; i < numPeople(); ++i) {
    if (!scripts_[i].holds_object) continue;
    if (initial_holder_ >= 0)
      throw InputError("person '" + scripts_[i].name + "': holds_object: '" + scripts_[initial_holder_].name +
                       "' already holds the bottle at t = 0");
    initial_holder_ = i;
  }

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

// ---------------------------------------------------------------------------------------------------------
// Scripts

void People::bodyPose(int i, double t, double& x, double& y, double& yaw, double& vx, double& vy,
                      double& vyaw) const {
  const std::vector<BodyWaypoint>& w = scripts_[i].body;
  int k;
  double tau = 0, dur = 1;
  if (!segmentAt(w, t, k, tau, dur)) {
    x = w[k].x;
    y = w[k].y;
    yaw = w[k].yaw;
    vx = vy = vyaw = 0;
    return;
  }
  const double s = minimumJerk(tau), sd = minimumJerkRate(tau) / dur;
  const BodyWaypoint &a = w[k], &b = w[k + 1];
  x = a.x + s * (b.x - a.x);
  y = a.y + s * (b.y - a.y);
  yaw = a.yaw + s * (b.yaw - a.yaw);
  vx = sd * (b.x - a.x);
  vy = sd * (b.y - a.y);
  vyaw = sd * (b.yaw - a.yaw);
}

void People::scriptHand(int i, double t, Vector3d& pos, Vector3d& vel) const {
  double x, y, yaw, vx, vy, vyaw;
  bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
  const std::vector<HandWaypoint>& w = scripts_[i].hand;
  int k;
  double tau = 0, dur = 1;
  Vector3d pl, vl = Vector3d::Zero();
  if (!segmentAt(w, t, k, tau, dur)) {
    pl = w[k].pos;
  } else {
    pl = w[k].pos + minimumJerk(tau) * (w[k + 1].pos - w[k].pos);
    vl = minimumJerkRate(tau) / dur * (w[k + 1].pos - w[k].pos);
  }
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vector3d r(c * pl.x() - s * pl.y(), s * pl.x() + c * pl.y(), pl.z());
  const Vector3d rv(c * vl.x() - s * vl.y(), s * vl.x() + c * vl.y(), vl.z());
  pos = Vector3d(x + r.x(), y + r.y(), r.z());
  vel = Vector3d(vx - vyaw * r.y(), vy + vyaw * r.x(), 0) + rv;
}

double People::figureClearance(const mjModel* m, int i, double t, const Vector3d& c, int* geom) const {
  double x, y, yaw, vx, vy, vyaw;
  bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
  // The bottle's axis in the person's frame (the frame is yawed only: the axis stays vertical).
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Vector3d rel(c.x() - x, c.y() - y, c.z());
  const Vector3d local(cy * rel.x() + sy * rel.y(), -sy * rel.x() + cy * rel.y(), rel.z());
  const auto pointToSegment = [](const Vector3d& p, const Vector3d& a, const Vector3d& b) {
    const Vector3d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + s * ab)).norm();
  };
  double best = 1e9;
  const int b = rt_[i].body_id;
  for (int g = m->body_geomadr[b]; g < m->body_geomadr[b] + m->body_geomnum[b]; ++g) {
    if (!m->geom_contype[g] && !m->geom_conaffinity[g]) continue;
    const Vector3d gp = read3(m->geom_pos + 3 * g);
    double radius = m->geom_rbound[g], half = 0;
    Vector3d axis = Vector3d::UnitZ();
    if (m->geom_type[g] == mjGEOM_CAPSULE || m->geom_type[g] == mjGEOM_SPHERE) {
      radius = m->geom_size[3 * g];
      if (m->geom_type[g] == mjGEOM_CAPSULE) {
        half = m->geom_size[3 * g + 1];
        axis = rotate(m->geom_quat + 4 * g, Vector3d::UnitZ());
      }
    }
    // The nearest of points along the bottle's axis (every 2.5 cm or finer) to the geom's segment.
    constexpr int kAxisSamples = 9;
    for (int k = 0; k < kAxisSamples; ++k) {
      const double z = object_half_height_ * (2.0 * k / (kAxisSamples - 1) - 1);
      const double dist = pointToSegment(local + Vector3d(0, 0, z), gp - half * axis, gp + half * axis) - radius -
                          object_radius_;
      if (dist < best) {
        best = dist;
        if (geom) *geom = g;
      }
    }
  }
  return best;
}

Vector3d People::nearestOnArc(const Vector3d& p, const Vector3d& v, const Vector3d& g, const Vector3d& target,
                              double s_max, double* s_best) {
  const auto at = [&](double s) -> Vector3d { return p + v * s + 0.5 * s * s * g; };
  double best_s = 0, best_d2 = (p - target).squaredNorm();
  constexpr int kSamples = 48;
  for (int k = 1; k <= kSamples && s_max > 0; ++k) {
    const double s = s_max * k / kSamples;
    const double d2 = (at(s) - target).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
    }
  }
  // Newton on d/ds |arc(s) - target|^2 / 2 = D . (v + g s).
  double s = best_s;
  for (int it = 0; it < 4; ++it) {
    const Vector3d D = at(s) - target, w = v + g * s;
    const double f1 = D.dot(w), f2 = w.squaredNorm() + D.dot(g);
    if (!(f2 > 0)) break;
    s = std::clamp(s - f1 / f2, 0.0, std::max(s_max, 0.0));
  }
  if ((at(s) - target).squaredNorm() < best_d2) best_s = s;
  if (s_best) *s_best = best_s;
  return at(best_s);
}

// ---------------------------------------------------------------------------------------------------------
// Set-up and the step

void People::setUp(mjModel* m, mjData* d) {
  const double t = d->time;
  holder_ = -1;
  next_throw_ = 0;
  phase_ = ThrowPhase::kIdle;
  counters_ = PeopleCounters{};
  n_events_ = lost_events_ = 0;
  for (ThrowRecord& rec : throws_) rec.outcome = ThrowRecord::Outcome::kPending;
  for (int i = 0; i < numPeople(); ++i) {
    Runtime& r = rt_[i];
    r.mode = HandMode::kScript;
    r.next_push = 0;
    r.status = PersonStatus{};
    double x, y, yaw, vx, vy, vyaw;
    bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
    write3(d->mocap_pos + 3 * r.body_mocap, Vector3d(x, y, 0));
    yawQuat(yaw, d->mocap_quat + 4 * r.body_mocap);
    Vector3d hand, vel;
    scriptHand(i, t, hand, vel);
    write3(d->mocap_pos + 3 * r.hand_mocap, hand);
    yawQuat(yaw, d->mocap_quat + 4 * r.hand_mocap);
    r.status.hand = hand;
    if (r.arm_geom >= 0) {
      mju_zero3(m->geom_pos + 3 * r.arm_geom);
      mju_unit4(m->geom_quat + 4 * r.arm_geom);
    }
    updateArm(m, d, i, t);
    m->eq_active[r.weld] = 0;
  }
  if (initial_holder_ >= 0) {
    const Runtime& r = rt_[initial_holder_];
    const mjtNum* hq = d->mocap_quat + 4 * r.hand_mocap;
    const Vector3d hand = read3(d->mocap_pos + 3 * r.hand_mocap);
    mjtNum* q = d->qpos + object_qpos_;
    write3(q, hand + rotate(hq, scripts_[initial_holder_].grip_offset));
    q[3] = 1;
    q[4] = q[5] = q[6] = 0;
    for (int k = 0; k < 6; ++k) d->qvel[object_dof_ + k] = 0;
    weldOn(m, initial_holder_, d->mocap_pos + 3 * r.hand_mocap, hq, d);
  }
  mj_forward(m, d);
  last_t_ = t;
  set_up_ = true;
}

void People::update(mjModel* m, mjData* d, double t) {
  // setUp() places a held bottle by writing its qpos: only before the run (World::addPeople), never here.
  if (!set_up_) throw std::logic_error("People::update() before People::setUp()");
  const double dt = t > last_t_ ? t - last_t_ : m->opt.timestep;
  last_t_ = t;

  // The figures follow their scripts.
  for (int i = 0; i < numPeople(); ++i) {
    const Runtime& r = rt_[i];
    double x, y, yaw, vx, vy, vyaw;
    bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
    write3(d->mocap_pos + 3 * r.body_mocap, Vector3d(x, y, 0));
    yawQuat(yaw, d->mocap_quat + 4 * r.body_mocap);
  }

  // Handover: both pads on the held bottle (last step's contacts) -> let go.
  if (holder_ >= 0 && scripts_[holder_].release_on_grasp && pad_geom_[0] >= 0 &&
      bottleTouches(d, pad_geom_[0]) && bottleTouches(d, pad_geom_[1])) {
    addEvent(t, holder_, PeopleEventKind::kHandoverRelease);
    ++counters_.handovers;
    weldOff(m, holder_);
  }

  advanceThrow(m, d, t);

  // A push under way needs the robot point's pose and velocity of this state (see people.h).
  bool fresh_kinematics = false;
  for (int i = 0; i < numPeople() && !fresh_kinematics; ++i) {
    const Runtime& r = rt_[i];
    const std::vector<SpringPush>& pushes = scripts_[i].pushes;
    fresh_kinematics = r.mode == HandMode::kPushReach || r.mode == HandMode::kPushAttached ||
                       (r.next_push < static_cast<int>(pushes.size()) &&
                        t >= pushes[r.next_push].start_s - pushes[r.next_push].reach_s - kTimeEps);
  }
  if (fresh_kinematics) {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
  }

  for (int i = 0; i < numPeople(); ++i) {
    Runtime& r = rt_[i];
    double x, y, yaw, vx, vy, vyaw;
    bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
    mjtNum* hq = d->mocap_quat + 4 * r.hand_mocap;
    yawQuat(yaw, hq);
    Vector3d pos;
    handPose(m, d, i, t, dt, pos);
    write3(d->mocap_pos + 3 * r.hand_mocap, pos);
    r.status.hand = pos;
    if (r.status.spring_on) applySpring(m, d, i);
    updateArm(m, d, i, t);
  }

  checkFlight(m, d, t);
}

// The hand's position at t (and rt_[i].hand_vel), by its mode; pushes start and end here.
void People::handPose(mjModel* m, mjData* d, int i, double t, double dt, Vector3d& pos) {
  Runtime& r = rt_[i];
  const PersonScript& s = scripts_[i];
  Vector3d sp, sv;
  scriptHand(i, t, sp, sv);
  const int n_push = static_cast<int>(s.pushes.size());

  if ((r.mode == HandMode::kScript || r.mode == HandMode::kReturn) && r.next_push < n_push &&
      t >= s.pushes[r.next_push].start_s - s.pushes[r.next_push].reach_s - kTimeEps) {
    r.mode = HandMode::kPushReach;
  }
  if (r.mode == HandMode::kPushReach && t >= s.pushes[r.next_push].start_s - kTimeEps) {
    // Attach at rest: the anchor is the point; the move in the root body's frame of now.
    const SpringPush& p = s.pushes[r.next_push];
    r.anchor0 = read3(d->site_xpos + 3 * r.push_site[r.next_push]);
    const mjtNum* R = d->xmat + 9 * r.push_root[r.next_push];  // row-major, world <- body
    Eigen::Matrix3d Rm;
    Rm << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    r.disp = Rm * p.move_base;
    r.mode = HandMode::kPushAttached;
    r.status.spring_on = true;
    addEvent(t, i, PeopleEventKind::kPushAttach);
  }
  if (r.mode == HandMode::kPushAttached) {
    const SpringPush& p = s.pushes[r.next_push];
    if (t >= p.start_s + p.move_s + p.hold_s - kTimeEps) {
      r.status.spring_on = false;
      r.status.spring_force.setZero();
      addEvent(t, i, PeopleEventKind::kPushRelease);
      r.from = r.status.hand;
      r.mode_t0 = t;
      r.mode_dur = p.reach_s;
      r.mode = HandMode::kReturn;
      ++r.next_push;
    }
  }
  if (r.mode == HandMode::kFollow && t >= r.mode_t0 + r.mode_dur - kTimeEps) {
    r.from = r.follow_p + 0.5 * r.mode_dur * r.follow_v;  // where the follow-through stops
    r.mode_t0 += r.mode_dur;
    r.mode_dur = kReturnS;
    r.mode = HandMode::kReturn;
  }

  switch (r.mode) {
    case HandMode::kScript:
      pos = sp;
      r.hand_vel = sv;
      return;
    case HandMode::kReturn: {
      const double tau = (t - r.mode_t0) / r.mode_dur;
      if (tau >= 1 - kTimeEps) {
        r.mode = HandMode::kScript;
        pos = sp;
        r.hand_vel = sv;
        return;
      }
      const double sg = minimumJerk(std::max(tau, 0.0));
      pos = r.from + sg * (sp - r.from);
      r.hand_vel = minimumJerkRate(std::max(tau, 0.0)) / r.mode_dur * (sp - r.from) + sg * sv;
      return;
    }
    case HandMode::kPushReach: {
      const SpringPush& p = s.pushes[r.next_push];
      const double tau = std::clamp((t - (p.start_s - p.reach_s)) / p.reach_s, 0.0, 1.0);
      const double sg = minimumJerk(tau);
      const Vector3d site = read3(d->site_xpos + 3 * r.push_site[r.next_push]);
      pos = sp + sg * (site - sp);
      r.hand_vel = (1 - sg) * sv;
      return;
    }
    case HandMode::kPushAttached: {
      const SpringPush& p = s.pushes[r.next_push];
      const double u = t - p.start_s;
      if (u < p.move_s) {
        const double tau = std::max(u, 0.0) / p.move_s;
        pos = r.anchor0 + minimumJerk(tau) * r.disp;
        r.hand_vel = minimumJerkRate(tau) / p.move_s * r.disp;
      } else {
        pos = r.anchor0 + r.disp;
        r.hand_vel.setZero();
      }
      return;
    }
    case HandMode::kThrowPrep: {
      const ThrowRecord& rec = throws_[next_throw_];
      const double tau = std::clamp((t - rec.t_prep) / (rec.t_start - rec.t_prep), 0.0, 1.0);
      const Vector3d goal = rec.windup_start - heldOffset(m, i, d->mocap_quat + 4 * r.hand_mocap);
      const double sg = minimumJerk(tau);
      pos = sp + sg * (goal - sp);
      r.hand_vel = (1 - sg) * sv + minimumJerkRate(tau) / (rec.t_start - rec.t_prep) * (goal - sp);
      return;
    }
    case HandMode::kWindup: {
      // The bottle's path: constant acceleration from rest at S; the hand leads it by the weld's lag.
      const ThrowRecord& rec = throws_[next_throw_];
      const Throw& th = throw_specs_[next_throw_];
      const double u = std::clamp(t - rec.t_start, 0.0, th.windup_s);
      const Vector3d a = rec.release_vel / th.windup_s;
      const Vector3d xb = rec.windup_start + 0.5 * u * u * a, vb = u * a;
      pos = xb - heldOffset(m, i, d->mocap_quat + 4 * r.hand_mocap);
      r.hand_vel = vb;
      if (th.compensate_weld_lag) {
        pos += r.lag_c1 * vb + r.lag_c2 * a;
        r.hand_vel += r.lag_c1 * a;
      }
      return;
    }
    case HandMode::kFollow: {  // uniform deceleration to rest over mode_dur (the wind-up's duration)
      const double u = std::clamp(t - r.mode_t0, 0.0, r.mode_dur);
      pos = r.follow_p + u * r.follow_v - 0.5 * u * u / r.mode_dur * r.follow_v;
      r.hand_vel = (1 - u / r.mode_dur) * r.follow_v;
      return;
    }
    case HandMode::kChase: {
      // Towards the point of the bottle's ballistic prediction nearest to the script hand, within reach.
      Vector3d p, v;
      mjtNum q[4];
      bottleState(d, p, v, q);
      double s_max = kMaxPredictionS;
      if (gravity_.z() < 0 && p.z() > 0) {
        const double gz = -gravity_.z();
        s_max = std::min(s_max, (v.z() + std::sqrt(v.z() * v.z() + 2 * gz * p.z())) / gz);
      }
      const Vector3d nearest = nearestOnArc(p, v, gravity_, sp, s_max);
      const Vector3d goal = sp + clampNorm(nearest - sp, s.catch_reach_m);
      const Vector3d step = clampNorm(goal - r.status.hand, s.catch_speed_mps * dt);
      pos = r.status.hand + step;
      r.hand_vel = step / dt;
      return;
    }
  }
  pos = sp;
}

Vector3d People::heldOffset(const mjModel* m, int i, const mjtNum quat[4]) const {
  return rotate(quat, read3(m->eq_data + mjNEQDATA * rt_[i].weld + 3));
}

void People::advanceThrow(mjModel* m, mjData* d, double t) {
  if (next_throw_ >= numThrows()) return;
  ThrowRecord& rec = throws_[next_throw_];
  const Throw& th = throw_specs_[next_throw_];
  Runtime& thrower = rt_[rec.from];
  switch (phase_) {
    case ThrowPhase::kIdle:
      if (t < rec.t_prep - kTimeEps) return;
      if (holder_ != rec.from) {  // the robot took it, or the last catch failed
        rec.outcome = ThrowRecord::Outcome::kSkipped;
        ++counters_.skipped;
        addEvent(t, rec.from, PeopleEventKind::kThrowSkipped);
        ++next_throw_;
        return;
      }
      phase_ = ThrowPhase::kPrep;
      thrower.mode = HandMode::kThrowPrep;
      return;
    case ThrowPhase::kPrep:
      if (t < rec.t_start - kTimeEps) return;
      phase_ = ThrowPhase::kWindup;
      thrower.mode = HandMode::kWindup;
      return;
    case ThrowPhase::kWindup: {
      if (t < rec.t_release - kTimeEps) return;
      // The hand's state at the release (the end of the wind-up path), from which it follows through.
      const Vector3d a = rec.release_vel / th.windup_s;
      thrower.follow_p = rec.release_pos - heldOffset(m, rec.from, d->mocap_quat + 4 * thrower.hand_mocap);
      thrower.follow_v = rec.release_vel;
      if (th.compensate_weld_lag) {
        thrower.follow_p += thrower.lag_c1 * rec.release_vel + thrower.lag_c2 * a;
        thrower.follow_v += thrower.lag_c1 * a;
      }
      thrower.mode = HandMode::kFollow;
      thrower.mode_t0 = rec.t_release;
      thrower.mode_dur = th.windup_s;
      if (holder_ != rec.from) {  // taken from the hand during the wind-up: no throw
        rec.outcome = ThrowRecord::Outcome::kSkipped;
        ++counters_.skipped;
        addEvent(t, rec.from, PeopleEventKind::kThrowSkipped);
        ++next_throw_;
        phase_ = ThrowPhase::kIdle;
        return;
      }
      mjtNum q[4];
      bottleState(d, rec.bottle_pos_at_release, rec.bottle_vel_at_release, q);
      weldOff(m, rec.from);
      rec.outcome = ThrowRecord::Outcome::kInFlight;
      ++counters_.throws;
      addEvent(t, rec.from, PeopleEventKind::kThrowRelease);
      phase_ = ThrowPhase::kFlight;
      if (th.caught) rt_[rec.to].mode = HandMode::kChase;
      return;
    }
    case ThrowPhase::kFlight:
      return;  // checkFlight()
  }
}

void People::checkFlight(mjModel* m, mjData* d, double t) {
  if (phase_ != ThrowPhase::kFlight) return;
  ThrowRecord& rec = throws_[next_throw_];
  Runtime& catcher = rt_[rec.to];
  const auto end = [&](ThrowRecord::Outcome outcome) {
    rec.outcome = outcome;
    if (catcher.mode == HandMode::kChase) {
      catcher.from = catcher.status.hand;
      catcher.mode_t0 = t;
      catcher.mode_dur = kReturnS;
      catcher.mode = HandMode::kReturn;
    }
    phase_ = ThrowPhase::kIdle;
    ++next_throw_;
  };
  if (bottleOnFloor(m, d)) {
    ++counters_.drops;
    addEvent(t, rec.to, PeopleEventKind::kDrop);
    end(ThrowRecord::Outcome::kDropped);
    return;
  }
  if (catcher.mode == HandMode::kChase) {
    Vector3d p, v;
    mjtNum q[4];
    bottleState(d, p, v, q);
    const double dist = (p - catcher.status.hand).norm();
    if (dist <= scripts_[rec.to].catch_radius_m) {
      weldOn(m, rec.to, d->mocap_pos + 3 * catcher.hand_mocap, d->mocap_quat + 4 * catcher.hand_mocap, d);
      rec.t_catch = t;
      rec.catch_distance_m = dist;
      ++counters_.catches;
      addEvent(t, rec.to, PeopleEventKind::kCatch);
      end(ThrowRecord::Outcome::kCaught);
      return;
    }
  }
  if (t > rec.t_arrival + kMissAfterS) {
    ++counters_.misses;
    addEvent(t, rec.to, PeopleEventKind::kThrowMissed);
    end(ThrowRecord::Outcome::kMissed);
  }
}

void People::applySpring(mjModel* m, mjData* d, int i) {
  Runtime& r = rt_[i];
  const SpringPush& p = scripts_[i].pushes[r.next_push];
  const int site = r.push_site[r.next_push];
  const Vector3d point = read3(d->site_xpos + 3 * site);
  mjtNum vel6[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, site, vel6, 0);  // [angular; linear], world orientation, at the site
  const Vector3d v_point(vel6[3], vel6[4], vel6[5]);
  const Vector3d f = p.stiffness * (r.status.hand - point) + p.damping * (r.hand_vel - v_point);
  mjtNum force[3] = {f.x(), f.y(), f.z()}, torque[3] = {0, 0, 0}, pt[3] = {point.x(), point.y(), point.z()};
  mj_applyFT(m, d, force, torque, pt, m->site_bodyid[site], d->qfrc_applied);
  r.status.spring_force = f;
  r.status.spring_point = point;
}

void People::updateArm(mjModel* m, mjData* d, int i, double t) {
  const Runtime& r = rt_[i];
  if (r.arm_mocap < 0) return;
  double x, y, yaw, vx, vy, vyaw;
  bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vector3d shoulder(x + c * kRightShoulder.x() - s * kRightShoulder.y(),
                          y + s * kRightShoulder.x() + c * kRightShoulder.y(), kRightShoulder.z());
  const Vector3d dir = r.status.hand - shoulder;
  const double len = dir.norm();
  if (len < 1e-6) return;
  write3(d->mocap_pos + 3 * r.arm_mocap, 0.5 * (shoulder + r.status.hand));
  mjtNum z[3] = {dir.x(), dir.y(), dir.z()};
  mju_quatZ2Vec(d->mocap_quat + 4 * r.arm_mocap, z);
  m->geom_size[3 * r.arm_geom + 1] = 0.5 * len;
  m->geom_rbound[r.arm_geom] = m->geom_size[3 * r.arm_geom] + 0.5 * len;
}

void People::weldOn(mjModel* m, int i, const mjtNum hand_pos[3], const mjtNum hand_quat[4], const mjData* d) {
  const mjtNum* q = d->qpos + object_qpos_;
  mjtNum p_obj[3] = {q[0], q[1], q[2]}, q_obj[4] = {q[3], q[4], q[5], q[6]};
  mju_normalize4(q_obj);
  setWeldRelativePose(m->eq_data + mjNEQDATA * rt_[i].weld, hand_pos, hand_quat, p_obj, q_obj);
  m->eq_active[rt_[i].weld] = 1;
  rt_[i].status.holding = true;
  holder_ = i;
}

void People::weldOff(mjModel* m, int i) {
  m->eq_active[rt_[i].weld] = 0;
  rt_[i].status.holding = false;
  if (holder_ == i) holder_ = -1;
}

bool People::bottleTouches(const mjData* d, int geom) const {
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    const bool b1 = g1 >= object_geom0_ && g1 < object_geom0_ + object_ngeom_;
    const bool b2 = g2 >= object_geom0_ && g2 < object_geom0_ + object_ngeom_;
    if ((b1 && g2 == geom) || (b2 && g1 == geom)) return true;
  }
  return false;
}

bool People::bottleOnFloor(const mjModel* m, const mjData* d) const {
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    const bool b1 = g1 >= object_geom0_ && g1 < object_geom0_ + object_ngeom_;
    const bool b2 = g2 >= object_geom0_ && g2 < object_geom0_ + object_ngeom_;
    const int other = b1 ? g2 : (b2 ? g1 : -1);
    if (other >= 0 && m->geom_bodyid[other] == 0 && m->geom_type[other] == mjGEOM_PLANE) return true;
  }
  return false;
}

void People::bottleState(const mjData* d, Vector3d& p, Vector3d& v, mjtNum quat[4]) const {
  const mjtNum* q = d->qpos + object_qpos_;
  p = read3(q);
  v = read3(d->qvel + object_dof_);  // a free joint's linear velocity: the body origin's, world frame
  for (int k = 0; k < 4; ++k) quat[k] = q[3 + k];
}

void People::addEvent(double t, int person, PeopleEventKind what) {
  if (n_events_ >= kMaxEvents) {
    ++lost_events_;
    return;
  }
  events_[n_events_++] = PeopleEvent{t, person, what};
}

Eigen::Vector3d People::bodyAt(int i, double t) const {
  double x, y, yaw, vx, vy, vyaw;
  bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
  return {x, y, yaw};
}

}  // namespace sag::sim
