// The people's kinematic scripts: where each body and hand is at t (waypoints, minimum jerk).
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


Eigen::Vector3d People::bodyAt(int i, double t) const {
  double x, y, yaw, vx, vy, vyaw;
  bodyPose(i, t, x, y, yaw, vx, vy, vyaw);
  return {x, y, yaw};
}

}  // namespace sag::sim
