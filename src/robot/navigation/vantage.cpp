#include "robot/navigation/vantage.h"

#include <algorithm>
#include <cmath>

namespace sag::navigation {

VantageFinder::VantageFinder(const ObstacleMap& map, const VantageParams& p)
    : p_(p), stamp_(static_cast<size_t>(map.cells()) * static_cast<size_t>(map.cells()), 0) {}

int VantageFinder::unseenInView(const ObstacleMap& map, const Eigen::Vector2d& at, const Eigen::Vector2d& origin) {
  const double step = 0.5 * map.params().cell_m, r2 = p_.region_m * p_.region_m;
  const int steps = static_cast<int>(p_.range_m / step);
  ++count_;
  int unseen = 0;
  for (int k = 0; k < p_.rays; ++k) {
    const double a = 2 * M_PI * k / p_.rays;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    for (int s = 1; s <= steps; ++s) {
      const Eigen::Vector2d q = at + (s * step) * dir;
      int ix, iy;
      if (!map.cellOf(q, ix, iy) || map.occupied(ix, iy)) break;
      std::uint32_t& stamp = stamp_[static_cast<size_t>(iy * map.cells() + ix)];
      if (stamp == count_) continue;
      stamp = count_;
      if (!map.observed(ix, iy) && (q - origin).squaredNorm() <= r2) ++unseen;
    }
  }
  return unseen;
}

void VantageFinder::begin(const ObstacleMap& map, const GridPlanner& grown, const Eigen::Vector2d& base,
                          const Eigen::Vector2d* visited, int n_visited, const Eigen::Vector2d& origin) {
  todo_.count = 0;
  next_ = 0;
  origin_ = origin;
  for (double r : p_.rings_m) {
    for (int k = 0; k < p_.bearings && todo_.count < Vantages::kMax; ++k) {
      const double a = 2 * M_PI * k / p_.bearings;
      const Eigen::Vector2d c = base + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      int ix, iy;
      if (!map.cellOf(c, ix, iy) || grown.blocked(ix, iy)) continue;
      bool near = false;
      for (int v = 0; v < n_visited; ++v) near = near || (c - visited[v]).norm() < p_.visited_m;
      if (!near) todo_.best[todo_.count++] = {c, 0};
    }
  }
}

bool VantageFinder::step(const ObstacleMap& map, Vantages& out) {
  if (next_ == 0) out.count = 0;
  if (next_ < todo_.count) {
    Vantage v = todo_.best[next_++];
    v.unseen = unseenInView(map, v.xy, origin_);
    if (v.unseen >= p_.min_unseen) out.best[out.count++] = v;
  }
  if (next_ < todo_.count) return false;
  std::sort(out.best.begin(), out.best.begin() + out.count,
            [](const Vantage& a, const Vantage& b) { return a.unseen > b.unseen; });
  return true;
}

void VantageFinder::rank(const ObstacleMap& map, const GridPlanner& grown, const Eigen::Vector2d& base,
                         const Eigen::Vector2d& origin, const Eigen::Vector2d* visited, int n_visited, Vantages& out) {
  begin(map, grown, base, visited, n_visited, origin);
  while (!step(map, out)) {
  }
}

}  // namespace sag::navigation
