// Where to look from next, when the Search's scans found nothing (issue 27): a target hidden behind a wall or a
// tall box is in the map's shadow, the floor no ray has seen. Candidate places on rings about the robot, free of
// every grown obstacle, are scored by how many unseen cells of the search region (a disc about where the search
// began) a camera there would see: 2-D rays in every direction out to its range, through free and unseen cells,
// stopped by obstacles, each cell counted once. The search's scans turn the camera all round, hence every
// direction. The best first; places near one already visited are left out. Scoring a candidate costs about half a
// millisecond, so a caller in a control loop scores one per tick (begin, then step until it returns true). Sized
// at construction; nothing allocates after it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "robot/navigation/grid_planner.h"
#include "robot/navigation/obstacle_map.h"

namespace sag::navigation {

struct VantageParams {
  std::array<double, 2> rings_m{1.5, 2.5};  // candidates this far from the robot [m]
  int bearings = 16;                         // per ring
  double range_m = 4.0;                      // the camera's depth range [m]
  double region_m = 3.8;                     // the search region's radius about its origin (the targets stand
                                             // within 3.5 m; the camera sees 4 m) [m]
  int rays = 360;                            // per candidate
  double visited_m = 1.0;                    // a candidate this near a visited place is left out [m]
  int min_unseen = 20;                       // fewer unseen cells in view: not worth the walk
};

struct Vantage {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // odometry frame [m]
  int unseen = 0;                                // unseen cells of the region in view from there
};

struct Vantages {
  static constexpr int kMax = 32;
  std::array<Vantage, kMax> best;  // best first
  int count = 0;
};

class VantageFinder {
 public:
  VantageFinder(const ObstacleMap& map, const VantageParams& p = {});
  // (the map, its obstacles grown by the planner's last plan or inflate(), where the robot is, the search region's
  // origin, the places visited) => the candidates worth a walk, best first.
  void rank(const ObstacleMap& map, const GridPlanner& grown, const Eigen::Vector2d& base,
            const Eigen::Vector2d& origin, const Eigen::Vector2d* visited, int n_visited, Vantages& out);
  // The same in steps: begin() lists the free candidates not near a visited place; each step() scores one, and
  // returns true once all are, `out` then holding those worth a walk, best first. The map must not change between.
  void begin(const ObstacleMap& map, const GridPlanner& grown, const Eigen::Vector2d& base,
             const Eigen::Vector2d* visited, int n_visited, const Eigen::Vector2d& origin);
  bool step(const ObstacleMap& map, Vantages& out);
  // Unseen cells of the region in view from `at`.
  int unseenInView(const ObstacleMap& map, const Eigen::Vector2d& at, const Eigen::Vector2d& origin);
  const VantageParams& params() const { return p_; }

 private:
  VantageParams p_;
  std::vector<std::uint32_t> stamp_;  // per cell: the count it was last counted in
  std::uint32_t count_ = 0;
  Vantages todo_;  // the candidates of begin()
  int next_ = 0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
};

}  // namespace sag::navigation
