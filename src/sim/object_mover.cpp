#include "sim/object_mover.h"

#include <algorithm>
#include <cmath>

#include "common/config.h"

namespace sag::sim {

namespace {
constexpr double kTimeEps = 1e-9;  // same tolerance as World's pushes [s]

double minimumJerk(double tau) { return tau * tau * tau * (10 + tau * (-15 + 6 * tau)); }  // 0 -> 1

bool finite(const ObjectMove& mv) {
  return std::isfinite(mv.start_s) && std::isfinite(mv.duration_s) && mv.to.allFinite() &&
         std::isfinite(mv.lift_m);
}
}  // namespace

void setWeldRelativePose(mjtNum* data, const mjtNum p1[3], const mjtNum q1[4], const mjtNum p2[3],
                         const mjtNum q2[4]) {
  mjtNum q1_inv[4], diff[3];
  mju_negQuat(q1_inv, q1);
  mju_sub3(diff, p2, p1);
  mju_zero3(data);                       // anchor: body2's origin
  mju_rotVecQuat(data + 3, diff, q1_inv);  // body2's origin in body1's frame
  mju_mulQuat(data + 6, q1_inv, q2);       // body2's orientation in body1's frame
}

ObjectMover::ObjectMover(const mjModel* m, const std::string& carrier_body, const std::string& weld,
                         const std::string& object_body) {
  carrier_body_ = mj_name2id(m, mjOBJ_BODY, carrier_body.c_str());
  if (carrier_body_ < 0) throw InputError("the scene has no carrier body '" + carrier_body + "'");
  mocap_ = m->body_mocapid[carrier_body_];
  if (mocap_ < 0) throw InputError("the carrier body '" + carrier_body + "' is not a mocap body");

  object_body_ = mj_name2id(m, mjOBJ_BODY, object_body.c_str());
  if (object_body_ < 0) throw InputError("the scene has no object body '" + object_body + "'");
  const int jnt = m->body_jntadr[object_body_];
  if (jnt < 0 || m->jnt_type[jnt] != mjJNT_FREE) {
    throw InputError("the object body '" + object_body + "' has no free joint");
  }
  object_qpos_adr_ = m->jnt_qposadr[jnt];

  weld_ = mj_name2id(m, mjOBJ_EQUALITY, weld.c_str());
  if (weld_ < 0) throw InputError("the scene has no weld '" + weld + "'");
  if (m->eq_type[weld_] != mjEQ_WELD || m->eq_obj1id[weld_] != carrier_body_ ||
      m->eq_obj2id[weld_] != object_body_) {
    throw InputError("the equality '" + weld + "' is not a weld with body1 = '" + carrier_body +
                     "' and body2 = '" + object_body + "'");
  }
  moves_.reserve(8);
}

void ObjectMover::addMove(const ObjectMove& move) {
  if (!finite(move)) throw InputError("object move: a value is not finite");
  if (move.duration_s <= 0) throw InputError("object move: duration_s must be > 0");
  if (move.lift_m < 0) throw InputError("object move: lift_m must be >= 0");
  if (!moves_.empty()) {
    const ObjectMove& prev = moves_.back();
    if (move.start_s < prev.start_s + prev.duration_s - kTimeEps) {
      throw InputError("object move: starts at " + std::to_string(move.start_s) +
                       " s, before the previous move ends (" +
                       std::to_string(prev.start_s + prev.duration_s) + " s)");
    }
  }
  moves_.push_back(move);
}

void ObjectMover::update(mjModel* m, mjData* d, double t) {
  if (next_ >= static_cast<int>(moves_.size())) return;
  const ObjectMove& move = moves_[next_];
  if (!carrying_) {
    if (t < move.start_s - kTimeEps) return;  // the hand is idle, the weld off
    takeObject(m, d, move);
  }
  const double s = t - move.start_s;
  if (s >= move.duration_s - kTimeEps) {
    releaseObject(m);
    ++next_;
    return;
  }
  const Eigen::Vector3d p = carrierPosition(s);
  mjtNum* pos = d->mocap_pos + 3 * mocap_;
  for (int i = 0; i < 3; ++i) pos[i] = p[i];
}

void ObjectMover::takeObject(mjModel* m, mjData* d, const ObjectMove& move) {
  // The object's pose now (its free joint: body origin and orientation, world frame).
  const mjtNum* q = d->qpos + object_qpos_adr_;
  mjtNum p_obj[3] = {q[0], q[1], q[2]};
  mjtNum q_obj[4] = {q[3], q[4], q[5], q[6]};
  mju_normalize4(q_obj);

  // The hand closes on the object: the carrier at the object's pose.
  mjtNum* p_c = d->mocap_pos + 3 * mocap_;
  mjtNum* q_c = d->mocap_quat + 4 * mocap_;
  mju_copy3(p_c, p_obj);
  mju_copy4(q_c, q_obj);

  // The weld on, holding the relative pose of this instant: zero constraint error, the object does not jump.
  setWeldRelativePose(m->eq_data + mjNEQDATA * weld_, p_c, q_c, p_obj, q_obj);
  m->eq_active[weld_] = 1;
  carrying_ = true;

  // The path: up to h, across at h, down to the goal; leg durations proportional to their lengths.
  const Eigen::Vector3d p0(p_obj[0], p_obj[1], p_obj[2]);
  const double h = std::max(p0.z(), move.to.z()) + move.lift_m;
  path_.p[0] = p0;
  path_.p[1] = Eigen::Vector3d(p0.x(), p0.y(), h);
  path_.p[2] = Eigen::Vector3d(move.to.x(), move.to.y(), h);
  path_.p[3] = move.to;
  double len[3], total = 0;
  for (int i = 0; i < 3; ++i) total += len[i] = (path_.p[i + 1] - path_.p[i]).norm();
  double t_acc = 0;
  for (int i = 0; i < 3; ++i) {
    t_acc += total > 1e-9 ? move.duration_s * len[i] / total : (i == 2 ? move.duration_s : 0);
    path_.t_end[i] = t_acc;
  }
}

Eigen::Vector3d ObjectMover::carrierPosition(double s) const {
  double t_start = 0;
  for (int i = 0; i < 3; ++i) {
    const double t_end = path_.t_end[i];
    if (s < t_end && t_end - t_start > 0) {
      const double sigma = minimumJerk((s - t_start) / (t_end - t_start));
      return path_.p[i] + sigma * (path_.p[i + 1] - path_.p[i]);
    }
    t_start = t_end;
  }
  return path_.p[3];
}

void ObjectMover::releaseObject(mjModel* m) {
  m->eq_active[weld_] = 0;
  carrying_ = false;
}

}  // namespace sag::sim
