// GridPlanner: the Approach's path on the obstacle map (issue 27): A* over the map's cells, 8-connected, on the
// map with every obstacle grown by the robot's footprint radius and a margin, from the base to any free cell
// within goal_tolerance_m of the goal (the place to stand is near the target, whose support is an obstacle). A
// start inside a margin first leaves it (escape_m).
// The heuristic (the straight distance less the tolerance) never overestimates, so the path is a shortest one on
// the grid; it is then pulled taut through clear straight segments. Buffers sized at construction from the map's
// size: plan() allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "robot/navigation/obstacle_map.h"

namespace sag::navigation {

struct GridPlannerParams {
  double footprint_radius_m = 0.80;  // HyQReal's trunk: 1.33 x 0.70 m with the legs' swing, half its diagonal
  double margin_m = 0.10;            // [m]
  double goal_tolerance_m = 0.6;     // [m]
  // A start inside an obstacle's margin (the robot stood near it, or drifted into it) may leave the margin along
  // this much of its path, each step farther from the nearest obstacle [m].
  double escape_m = 1.0;
  int max_expansions = 60000;        // the search's budget, cells (a 240 x 240 map has 57 600)
};

enum class PlanStatus { Found, NoPath, StartBlocked, OutsideMap, Budget };  // StartBlocked: no escape
const char* toString(PlanStatus s);

struct Path {
  static constexpr int kMax = 256;
  std::array<Eigen::Vector2d, kMax> points;  // from the start to the end, odometry frame [m]
  int count = 0;
  double length_m = 0;  // along the points [m]
};

class GridPlanner {
 public:
  GridPlanner(const ObstacleMap& map, const GridPlannerParams& p = {});
  // (the map, where the base is, where it should get near) => the path. The map must be the constructor's size.
  // goal_tolerance_m < 0: the params'.
  PlanStatus plan(const ObstacleMap& map, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, Path& out,
                  double goal_tolerance_m = -1);
  // The map's obstacles grown, as plan() does first (for blocked() without a plan).
  void inflate(const ObstacleMap& map) { grow(map); }
  // The grown obstacles of the last plan(): a cell the footprint's centre may not enter.
  bool blocked(int ix, int iy) const { return blocked_[static_cast<size_t>(iy * n_ + ix)] != 0; }
  // Whether the footprint's centre may go straight from a to b on the last plan()'s grown obstacles (checked every
  // half cell, the ends excluded; off the map: not).
  bool lineClear(const ObstacleMap& map, const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

 private:
  void grow(const ObstacleMap& map);
  void trace(const ObstacleMap& map, int end, Path& out);
  bool clear(const ObstacleMap& map, int a, int b) const;
  struct Entry {
    float f;
    int cell;
  };
  GridPlannerParams p_;
  int n_;
  std::vector<std::uint8_t> blocked_, closed_;
  std::vector<std::uint16_t> clearance_;  // in a margin: the squared distance to the nearest obstacle [cells^2]
  std::vector<float> g_;
  std::vector<int> parent_, chain_;
  std::vector<Entry> heap_;        // capacity fixed: 8 pushes per expansion at most
  std::vector<std::array<int, 2>> disc_;  // the footprint's cell offsets
};

}  // namespace sag::navigation
