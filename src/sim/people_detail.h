// What the people's files (people.cpp: set-up and the step; people_script.cpp: the kinematic scripts;
// people_validate.cpp: the checks of the scripts) share: the timing constants and small vector helpers.
// Internal to src/sim/.
#pragma once

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace sag::sim::people_detail {

using Eigen::Vector3d;

inline constexpr double kTimeEps = 1e-9;           // same tolerance as World's pushes and ObjectMover [s]
inline constexpr double kReturnS = 0.5;            // hand back to its script after a throw or a catch [s]
inline constexpr double kThrowGapS = 0.5;          // the next throw's prep starts >= this after the last arrival [s]
inline constexpr double kCatchWindowS = 1.0;       // a catcher's hand is busy until arrival + this (validation) [s]
inline constexpr double kMissAfterS = 2.0;         // neither caught nor on the floor this long after arrival: a miss [s]
inline constexpr double kMaxPredictionS = 3.0;     // horizon of the catcher's ballistic prediction [s]
inline const Vector3d kRightShoulder(0, -0.205, 1.34);  // the visual arm's root, person frame (scene_arena.xml) [m]

inline double minimumJerk(double tau) { return tau * tau * tau * (10 + tau * (-15 + 6 * tau)); }  // 0 -> 1
inline double minimumJerkRate(double tau) { return 30 * tau * tau * (1 - tau) * (1 - tau); }      // d/dtau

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

inline Vector3d clampNorm(const Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vector3d(v * (max_norm / n)) : v;
}

inline void yawQuat(double yaw, mjtNum q[4]) {
  q[0] = std::cos(yaw / 2);
  q[1] = 0;
  q[2] = 0;
  q[3] = std::sin(yaw / 2);
}

inline Vector3d rotate(const mjtNum q[4], const Vector3d& v) {
  mjtNum in[3] = {v.x(), v.y(), v.z()}, out[3];
  mju_rotVecQuat(out, in, q);
  return {out[0], out[1], out[2]};
}

inline void write3(mjtNum* dst, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) dst[k] = v[k];
}
inline Vector3d read3(const mjtNum* src) { return {src[0], src[1], src[2]}; }

inline bool finite3(const Vector3d& v) { return v.allFinite(); }

inline std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  return buf;
}

}  // namespace sag::sim::people_detail
