// Navigator: the robot's map of what its base would hit and its path to the target (issue 27). Every n-th camera
// frame's depth goes into the obstacle map (odometry frame, the robot's own body filtered out), whatever the phase:
// the Search's scans fill it too. The Approach asks for a path to the target; it is replanned at most every
// replan_period_s (A* on a 240 x 240 grid costs milliseconds: a few times a second, not every tick) or when the
// goal moved. Fixed sizes from construction; nothing allocates after it.
#pragma once

#include <Eigen/Dense>

#include "robot/navigation/grid_planner.h"
#include "robot/navigation/obstacle_map.h"
#include "robot/navigation/vantage.h"

namespace sag::navigation {

struct NavigationParams {
  bool enabled = true;  // navigation.enabled: the Approach walks round what its map holds
  ObstacleMapParams map;
  // goal_tolerance_m here is the stand-off: the path ends at a free cell this near the target, from where the
  // Approach walks straight at it as the paper's does.
  GridPlannerParams planner{0.80, 0.10, 1.8};
  int pixel_stride = 8;              // every stride-th pixel of a depth image, both ways [px]
  int frame_every = 3;               // every n-th frame feeds the map (10 Hz of a 30 Hz camera)
  double replan_period_s = 0.5;      // [s]
  double replan_goal_moved_m = 0.2;  // a goal this far from the last plan's: replanned at once [m]
  // The trunk and the legs' reach as the camera sees them: points above this box about the trunk are the robot's.
  Eigen::Vector2d self_half_m{0.85, 0.55};  // [m]
};

class Navigator {
 public:
  explicit Navigator(const NavigationParams& p);
  const NavigationParams& params() const { return p_; }
  // A delivered depth frame (metres along the optical axis) with the camera's and the trunk's poses at its capture,
  // odometry frame. Only every frame_every-th one is used.
  void onDepth(const float* depth_m, int width, int height, const Eigen::Matrix3d& K, const Eigen::Vector3d& cam_pos,
               const Eigen::Matrix3d& cam_rot, const Eigen::Vector3d& base_pos, const Eigen::Matrix3d& base_rot);
  // A path from `start` to a free cell within the stand-off of `goal` (odometry frame; or within tolerance_m of it,
  // when >= 0), replanned when due or when `now`; the status of the plan the path is from.
  PlanStatus plan(double t, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double tolerance_m = -1,
                  bool now = false);
  // Where to look from next (vantage.h), on the map's obstacles grown now: all at once, or begun and then scored
  // one candidate per call of stepVantages() (true once done; the map may take frames meanwhile, the candidates are
  // those free at the start).
  void rankVantages(const Eigen::Vector2d& base, const Eigen::Vector2d& origin, const Eigen::Vector2d* visited,
                    int n_visited, Vantages& out) {
    beginVantages(base, origin, visited, n_visited);
    while (!stepVantages(out)) {
    }
  }
  void beginVantages(const Eigen::Vector2d& base, const Eigen::Vector2d& origin, const Eigen::Vector2d* visited,
                     int n_visited) {
    planner_.inflate(map_);
    vantages_.begin(map_, planner_, base, visited, n_visited, origin);
  }
  bool stepVantages(Vantages& out) { return vantages_.step(map_, out); }
  // The straight line from a to b is clear of every grown obstacle of the last plan.
  bool lineClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const { return planner_.lineClear(map_, a, b); }
  // An obstacle of the map (not grown) on the segment from a to b (what may hide b from a camera above a).
  bool blocksView(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  const Path& path() const { return path_; }
  PlanStatus status() const { return status_; }
  long plans() const { return plans_; }
  const ObstacleMap& map() const { return map_; }
  const GridPlanner& planner() const { return planner_; }  // its grown obstacles are the last plan's

 private:
  NavigationParams p_;
  ObstacleMap map_;
  GridPlanner planner_;
  VantageFinder vantages_;
  Path path_;
  PlanStatus status_ = PlanStatus::NoPath;
  double planned_at_ = -1e9;
  Eigen::Vector2d planned_goal_ = Eigen::Vector2d::Constant(1e9);
  long frames_ = 0, plans_ = 0;
};

// The point `lookahead_m` along the path beyond the point of it nearest to `from` (its end when nearer).
Eigen::Vector2d lookAhead(const Path& path, const Eigen::Vector2d& from, double lookahead_m);

}  // namespace sag::navigation
