#include "robot/navigation/grid_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sag::navigation {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Found: return "found";
    case PlanStatus::NoPath: return "no path";
    case PlanStatus::StartBlocked: return "the start is inside an obstacle's margin, with no way out";
    case PlanStatus::OutsideMap: return "the start or the goal is outside the map";
    case PlanStatus::Budget: return "the search's budget ran out";
  }
  return "?";
}

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace

GridPlanner::GridPlanner(const ObstacleMap& map, const GridPlannerParams& p) : p_(p), n_(map.cells()) {
  const size_t cells = static_cast<size_t>(n_) * static_cast<size_t>(n_);
  blocked_.assign(cells, 0);
  closed_.assign(cells, 0);
  g_.assign(cells, kInf);
  parent_.assign(cells, -1);
  heap_.reserve(8 * std::min(cells, static_cast<size_t>(p.max_expansions)) + 1);
  chain_.reserve(cells);
  const double r = (p.footprint_radius_m + p.margin_m) / map.params().cell_m;
  const int R = static_cast<int>(std::ceil(r));
  for (int dy = -R; dy <= R; ++dy) {
    for (int dx = -R; dx <= R; ++dx) {
      if (dx * dx + dy * dy <= r * r) disc_.push_back({dx, dy});
    }
  }
  clearance_.assign(cells, 0);
}

void GridPlanner::grow(const ObstacleMap& map) {
  std::fill(blocked_.begin(), blocked_.end(), 0);
  std::fill(clearance_.begin(), clearance_.end(), 0xFFFF);
  for (int iy = 0; iy < n_; ++iy) {
    for (int ix = 0; ix < n_; ++ix) {
      if (!map.occupied(ix, iy)) continue;
      for (const auto& d : disc_) {
        const int x = ix + d[0], y = iy + d[1];
        if (x < 0 || y < 0 || x >= n_ || y >= n_) continue;
        const size_t i = static_cast<size_t>(y * n_ + x);
        blocked_[i] = 1;
        clearance_[i] = std::min<std::uint16_t>(clearance_[i], static_cast<std::uint16_t>(d[0] * d[0] + d[1] * d[1]));
      }
    }
  }
}

PlanStatus GridPlanner::plan(const ObstacleMap& map, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                             Path& out, double goal_tolerance_m) {
  out.count = 0;
  out.length_m = 0;
  int sx, sy, gx, gy;
  if (map.cells() != n_ || !map.cellOf(start, sx, sy) || !map.cellOf(goal, gx, gy)) return PlanStatus::OutsideMap;
  grow(map);
  if (map.occupied(sx, sy)) return PlanStatus::StartBlocked;
  std::fill(closed_.begin(), closed_.end(), 0);
  std::fill(g_.begin(), g_.end(), kInf);
  heap_.clear();
  const double cell = map.params().cell_m, tol = (goal_tolerance_m < 0 ? p_.goal_tolerance_m : goal_tolerance_m) / cell;
  const float escape = static_cast<float>(p_.escape_m / cell);
  auto h = [&](int x, int y) { return static_cast<float>(std::max(0.0, std::hypot(x - gx, y - gy) - tol)); };
  const int s = sy * n_ + sx;
  g_[static_cast<size_t>(s)] = 0;
  parent_[static_cast<size_t>(s)] = -1;
  heap_.push_back({h(sx, sy), s});
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  static const float kCost[8] = {1, 1, 1, 1, static_cast<float>(M_SQRT2), static_cast<float>(M_SQRT2),
                                 static_cast<float>(M_SQRT2), static_cast<float>(M_SQRT2)};
  auto later = [](const Entry& a, const Entry& b) { return a.f > b.f; };  // a min-heap on f
  int expansions = 0;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const int c = heap_.back().cell;
    heap_.pop_back();
    if (closed_[static_cast<size_t>(c)]) continue;  // a stale entry
    if (++expansions > p_.max_expansions) return PlanStatus::Budget;
    closed_[static_cast<size_t>(c)] = 1;
    const int cx = c % n_, cy = c / n_;
    if (std::hypot(cx - gx, cy - gy) <= tol) {
      trace(map, c, out);
      return PlanStatus::Found;
    }
    for (int k = 0; k < 8; ++k) {
      const int x = cx + kDx[k], y = cy + kDy[k];
      if (x < 0 || y < 0 || x >= n_ || y >= n_) continue;
      const int nb = y * n_ + x;
      if (closed_[static_cast<size_t>(nb)]) continue;
      const float g = g_[static_cast<size_t>(c)] + kCost[k];
      // Into a margin only on the way out of the one the start is in (a path in a margin is one from the start),
      // each step farther from the nearest obstacle than the last.
      if (blocked_[static_cast<size_t>(nb)] &&
          (!blocked_[static_cast<size_t>(c)] || g > escape ||
           clearance_[static_cast<size_t>(nb)] <= clearance_[static_cast<size_t>(c)])) {
        continue;
      }
      if (g >= g_[static_cast<size_t>(nb)]) continue;
      g_[static_cast<size_t>(nb)] = g;
      parent_[static_cast<size_t>(nb)] = c;
      heap_.push_back({g + h(x, y), nb});
      std::push_heap(heap_.begin(), heap_.end(), later);
    }
  }
  return blocked(sx, sy) ? PlanStatus::StartBlocked : PlanStatus::NoPath;
}

bool GridPlanner::lineClear(const ObstacleMap& map, const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  int ix, iy;
  if (map.cells() != n_ || !map.cellOf(a, ix, iy) || !map.cellOf(b, ix, iy)) return false;
  const int steps = static_cast<int>(std::ceil((b - a).norm() / (0.5 * map.params().cell_m)));
  for (int k = 1; k < steps; ++k) {
    if (!map.cellOf(a + (b - a) * (static_cast<double>(k) / steps), ix, iy) || blocked(ix, iy)) return false;
  }
  return true;
}

// A segment between two cells' centres the footprint's centre may follow.
bool GridPlanner::clear(const ObstacleMap& map, int a, int b) const {
  return lineClear(map, map.centre(a % n_, a / n_), map.centre(b % n_, b / n_));
}

// The grid's cells from the start to the end, then pulled taut: from each kept cell, on to the farthest one in a
// clear straight line (an any-angle path through the grid path's cells).
void GridPlanner::trace(const ObstacleMap& map, int end, Path& out) {
  chain_.clear();
  for (int c = end; c >= 0; c = parent_[static_cast<size_t>(c)]) chain_.push_back(c);
  std::reverse(chain_.begin(), chain_.end());
  const int last = static_cast<int>(chain_.size()) - 1;
  out.count = 0;
  out.length_m = 0;
  int i = 0;
  out.points[out.count++] = map.centre(chain_[0] % n_, chain_[0] / n_);
  while (i < last && out.count < Path::kMax) {
    int j = i + 1;
    while (j < last && clear(map, chain_[static_cast<size_t>(i)], chain_[static_cast<size_t>(j + 1)])) ++j;
    const Eigen::Vector2d q = map.centre(chain_[static_cast<size_t>(j)] % n_, chain_[static_cast<size_t>(j)] / n_);
    out.length_m += (q - out.points[out.count - 1]).norm();
    out.points[out.count++] = q;
    i = j;
  }
}

}  // namespace sag::navigation
