// The Approach's obstacle map and path (robot/navigation/, issue 27): what a camera's points put in the map and
// what rays clear, and A* around obstacles checked against an independent Dijkstra on the same grown grid; the
// way out of a margin, the replanning, the path's look-ahead and walk, and where to look from next.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>

#include "robot/behavior/sag_motion.h"
#include "robot/navigation/grid_planner.h"
#include "robot/navigation/navigator.h"
#include "robot/navigation/obstacle_map.h"
#include "robot/navigation/vantage.h"

using namespace sag::navigation;

namespace {

// A wall of obstacle points from (x, y0) to (x, y1), 0.5 m tall, seen from a camera (at 1 m height at the origin).
void seeWall(ObstacleMap& map, double x, double y0, double y1, const Eigen::Vector3d& cam = {0, 0, 1.0}) {
  for (double y = y0; y <= y1; y += 0.02) {
    for (double z = 0.1; z <= 0.5; z += 0.05) map.addPoint(cam, Eigen::Vector3d(x, y, z));
  }
}

// Dijkstra, 8-connected, on the planner's grown grid: the shortest grid length to any cell within tol cells of
// the goal.
double dijkstra(const GridPlanner& planner, int n, int sx, int sy, int gx, int gy, double tol) {
  std::vector<double> d(static_cast<size_t>(n * n), INFINITY);
  using Q = std::pair<double, int>;
  std::priority_queue<Q, std::vector<Q>, std::greater<>> q;
  d[static_cast<size_t>(sy * n + sx)] = 0;
  q.push({0, sy * n + sx});
  while (!q.empty()) {
    const auto [dc, c] = q.top();
    q.pop();
    if (dc > d[static_cast<size_t>(c)]) continue;
    const int cx = c % n, cy = c / n;
    if (std::hypot(cx - gx, cy - gy) <= tol) return dc;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const int x = cx + dx, y = cy + dy;
        if ((!dx && !dy) || x < 0 || y < 0 || x >= n || y >= n || planner.blocked(x, y)) continue;
        const double nd = dc + std::hypot(dx, dy);
        if (nd < d[static_cast<size_t>(y * n + x)]) {
          d[static_cast<size_t>(y * n + x)] = nd;
          q.push({nd, y * n + x});
        }
      }
    }
  }
  return INFINITY;
}

}  // namespace

// Points on an obstacle mark their cells (two hits: one may be the depth's noise); floor points do not, and the
// rays to them clear the cells they pass low over; an obstacle seen often is not cleared by one low ray, only once
// its evidence is spent.
TEST(ObstacleMap, ObstaclesMarkTheirCellsAndTheFloorBehindClearsThem) {
  ObstacleMap map;
  const Eigen::Vector3d cam(0, 0, 1.0);
  map.addPoint(cam, Eigen::Vector3d(2.0, 0.0, 0.0));  // the floor
  EXPECT_FALSE(map.occupiedAt({2.0, 0.0}));
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));  // a box's face, once
  EXPECT_FALSE(map.occupiedAt({1.5, 0.0}));
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));  // twice
  EXPECT_TRUE(map.occupiedAt({1.5, 0.0}));
  map.addPoint(cam, Eigen::Vector3d(1.0, 0.0, 1.2));  // above the trunk: nothing
  // Seen four times (evidence 12, the bound), then the box moves away: the floor 0.3 m behind it, seen through its
  // cell at 0.17 m height, clears it after 7 rays (12 - 7 = 5 < 6), not before.
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));
  for (int k = 0; k < 6; ++k) {
    map.addPoint(cam, Eigen::Vector3d(1.8, 0.0, 0.0));
    EXPECT_TRUE(map.occupiedAt({1.5, 0.0})) << k;
  }
  map.addPoint(cam, Eigen::Vector3d(1.8, 0.0, 0.0));
  EXPECT_FALSE(map.occupiedAt({1.5, 0.0}));
  // A ray high over a cell says nothing of it: the cell at 0.5 m, passed at 0.75 m on the way to the floor at 2 m.
  map.addPoint(cam, Eigen::Vector3d(0.5, 0.0, 0.3));
  map.addPoint(cam, Eigen::Vector3d(0.5, 0.0, 0.3));
  map.addPoint(cam, Eigen::Vector3d(2.0, 0.0, 0.0));
  EXPECT_TRUE(map.occupiedAt({0.5, 0.0}));
  EXPECT_TRUE(map.occupiedAt({-7.0, 0.0}));  // outside the map
}

// A depth image of a camera looking straight down from 1 m at a 0.4 m high box: the box's top is an obstacle,
// the floor around it is not.
TEST(ObstacleMap, ADepthImageBackProjectsThroughTheIntrinsics) {
  const int w = 64, h = 48;
  Eigen::Matrix3d K;
  K << 40, 0, 32, 0, 40, 24, 0, 0, 1;
  std::vector<float> depth(static_cast<size_t>(w * h), 1.0f);  // the floor, 1 m below
  for (int v = 20; v < 28; ++v) {
    for (int u = 28; u < 36; ++u) depth[static_cast<size_t>(v * w + u)] = 0.6f;  // the box's top at 0.4 m
  }
  // Optical frame looking down (z along -z of the world), x along the world's x.
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  ObstacleMap map;
  map.addDepth(depth.data(), w, h, K, Eigen::Vector3d(1.0, 1.0, 1.0), R, 1);
  EXPECT_TRUE(map.occupiedAt({1.0, 1.0}));
  EXPECT_FALSE(map.occupiedAt({1.3, 1.3}));  // the floor at the image's corner
  EXPECT_GT(map.occupiedCount(), 4);
  EXPECT_LT(map.occupiedCount(), 40);  // the box's 8 x 8 pixels at 0.6 m: 0.12 m square, 3 x 3 to 4 x 4 cells
}

// A wall across the way: the path goes round it, keeps the footprint's margin from every obstacle, ends within
// the tolerance of the goal, and is as short as an independent Dijkstra's on the same grid (A* is optimal with
// its heuristic), the taut path no longer than that.
TEST(GridPlanner, GoesRoundAWallAsShortAsDijkstra) {
  ObstacleMap map;
  seeWall(map, 1.5, -1.0, 1.0);
  GridPlanner planner(map);
  Path path;
  const Eigen::Vector2d start(0, 0), goal(3.0, 0.2);
  ASSERT_EQ(planner.plan(map, start, goal, path), PlanStatus::Found);
  ASSERT_GE(path.count, 3);  // a turn at least
  const GridPlannerParams p;
  EXPECT_LE((path.points[path.count - 1] - goal).norm(), p.goal_tolerance_m + 0.05);
  // Along the path, every half cell: never nearer the wall than the footprint and its margin (less a cell).
  for (int i = 1; i < path.count; ++i) {
    const Eigen::Vector2d a = path.points[i - 1], b = path.points[i];
    for (double s = 0; s <= 1; s += 0.01) {
      const Eigen::Vector2d q = a + s * (b - a);
      const double to_wall = std::hypot(q.x() - 1.5, std::max(0.0, std::fabs(q.y()) - 1.0));
      EXPECT_GT(to_wall, p.footprint_radius_m + p.margin_m - 0.08) << i << " " << s;
    }
  }
  int sx, sy, gx, gy;
  map.cellOf(start, sx, sy);
  map.cellOf(goal, gx, gy);
  const double reference = dijkstra(planner, map.cells(), sx, sy, gx, gy, p.goal_tolerance_m / 0.05) * 0.05;
  EXPECT_LE(path.length_m, reference + 1e-6);
  EXPECT_GT(path.length_m, 3.0);  // longer than the straight 2.4 m to the tolerance: it went round
}

// A goal closed in by walls (seen from above: a ray from the origin would pass through a wall to the one behind
// it) has no path, a start inside an obstacle's margin is refused, and so is a point off the map; each with its
// reason.
TEST(GridPlanner, SaysWhyWhenThereIsNoPath) {
  ObstacleMap map;
  const Eigen::Vector3d above(4.0, 2.0, 3.0);
  seeWall(map, 3.0, 1.0, 3.0, above);
  seeWall(map, 5.0, 1.0, 3.0, above);
  for (double x = 3.0; x <= 5.0; x += 0.02) {
    for (double z = 0.1; z <= 0.5; z += 0.1) {
      map.addPoint(above, {x, 1.0, z});
      map.addPoint(above, {x, 3.0, z});
    }
  }
  GridPlanner planner(map);
  Path path;
  EXPECT_EQ(planner.plan(map, {0, 0}, {4.0, 2.0}, path), PlanStatus::NoPath);
  EXPECT_EQ(path.count, 0);
  EXPECT_EQ(planner.plan(map, {3.5, 1.3}, {0, -2.0}, path), PlanStatus::StartBlocked);  // in the closed room's margin
  EXPECT_EQ(planner.plan(map, {3.0, 2.0}, {0, -2.0}, path), PlanStatus::StartBlocked);  // on its wall
  EXPECT_EQ(planner.plan(map, {0, 0}, {9.0, 0}, path), PlanStatus::OutsideMap);
  EXPECT_STREQ(toString(PlanStatus::NoPath), "no path");
}

namespace {
// Every point of the path, every centimetre, from the wall segment x = 1.5, |y| <= 1 [m].
std::vector<double> wallDistances(const Path& path) {
  std::vector<double> d;
  for (int i = 1; i < path.count; ++i) {
    const Eigen::Vector2d a = path.points[i - 1], b = path.points[i];
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.01));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k) / n);
      d.push_back(std::hypot(q.x() - 1.5, std::max(0.0, std::fabs(q.y()) - 1.0)));
    }
  }
  return d;
}
}  // namespace

// A start 0.5 m from a wall, inside its 0.9 m margin (the robot drifted into it): the path first leaves the margin,
// each step farther from the wall (not along it towards the goal), then keeps the margin; a start with no way
// out within escape_m is refused.
TEST(GridPlanner, AStartInsideAMarginLeavesItOutwardsFirst) {
  ObstacleMap map;
  seeWall(map, 1.5, -1.0, 1.0);
  GridPlanner planner(map);
  const GridPlannerParams p;
  Path path;
  ASSERT_EQ(planner.plan(map, {1.0, 0.3}, {3.0, 0.0}, path), PlanStatus::Found);
  const std::vector<double> d = wallDistances(path);
  size_t out = 0;
  while (out < d.size() && d[out] < p.footprint_radius_m + p.margin_m - 0.05) ++out;
  ASSERT_LT(out, d.size());
  for (size_t k = 1; k < out; ++k) EXPECT_GE(d[k], d[k - 1] - 0.03) << k;  // outwards, within a cell's rounding
  for (size_t k = out; k < d.size(); ++k) EXPECT_GT(d[k], p.footprint_radius_m + p.margin_m - 0.08) << k;
  GridPlannerParams tight;
  tight.escape_m = 0.1;  // 0.4 m would be needed
  GridPlanner stuck(map, tight);
  EXPECT_EQ(stuck.plan(map, {1.0, 0.3}, {3.0, 0.0}, path), PlanStatus::StartBlocked);
}

// A face seen from the front: the unseen cells just behind it are obstacle (shadow_m), farther ones are not; once a
// ray sees the floor there, it is free.
TEST(ObstacleMap, TheUnseenBehindAFaceIsAnObstacleUntilSeen) {
  ObstacleMap map;
  map.addPoint({0, 0, 1.0}, {1.5, 0.0, 0.3});
  EXPECT_FALSE(map.occupiedAt({1.8, 0.0}));  // one hit: no face yet, no shadow
  map.addPoint({0, 0, 1.0}, {1.5, 0.0, 0.3});
  EXPECT_TRUE(map.occupiedAt({1.5, 0.0}));
  EXPECT_TRUE(map.occupiedAt({1.8, 0.0}));   // 0.3 m behind
  EXPECT_FALSE(map.occupiedAt({2.0, 0.0}));  // 0.5 m behind: beyond shadow_m
  map.addPoint({1.8, 1.0, 1.0}, {1.8, 0.0, 0.0});  // the floor there, seen from the side
  EXPECT_FALSE(map.occupiedAt({1.8, 0.0}));
  EXPECT_TRUE(map.occupiedAt({1.5, 0.0}));   // the face itself stays
  // The robot's own footprint is free and seen.
  const SelfBox self{Eigen::Vector3d(1.5, 0.0, 0.5), Eigen::Matrix3d::Identity(), Eigen::Vector2d(0.3, 0.2)};
  map.markFree(self);
  int ix, iy;
  map.cellOf({1.5, 0.0}, ix, iy);
  EXPECT_FALSE(map.occupied(ix, iy));
  EXPECT_TRUE(map.observed(ix, iy));
}

// The navigator plans at most every replan_period_s, unless the goal moved or a plan is asked for now.
TEST(Navigator, ReplansWhenDueOrWhenTheGoalMoved) {
  NavigationParams p;
  Navigator nav(p);
  EXPECT_EQ(nav.plan(0.0, {0, 0}, {3, 0}), PlanStatus::Found);
  EXPECT_EQ(nav.plans(), 1);
  nav.plan(0.1, {0.1, 0}, {3, 0});
  EXPECT_EQ(nav.plans(), 1);
  nav.plan(0.2, {0.1, 0}, {3, 0.5});  // the goal 0.5 m away from the last plan's
  EXPECT_EQ(nav.plans(), 2);
  nav.plan(0.3, {0.1, 0}, {3, 0.5}, -1, true);
  EXPECT_EQ(nav.plans(), 3);
  nav.plan(0.3 + p.replan_period_s, {0.1, 0}, {3, 0.5});
  EXPECT_EQ(nav.plans(), 4);
  // On an empty map the path is the straight line to the stand-off.
  EXPECT_EQ(nav.path().count, 2);
  EXPECT_NEAR(nav.path().length_m, std::hypot(2.9, 0.5) - p.planner.goal_tolerance_m, 0.08);
}

// The look-ahead point: along the path from the nearest point of it, round a corner, and its end when nearer.
TEST(Navigator, TheLookAheadPointFollowsThePathRoundItsCorners) {
  Path path;
  path.points[0] = {0, 0};
  path.points[1] = {1, 0};
  path.points[2] = {1, 1};
  path.count = 3;
  EXPECT_TRUE(lookAhead(path, {0.2, 0.1}, 0.5).isApprox(Eigen::Vector2d(0.7, 0), 1e-9));
  EXPECT_TRUE(lookAhead(path, {0.8, -0.1}, 0.5).isApprox(Eigen::Vector2d(1.0, 0.3), 1e-9));
  EXPECT_TRUE(lookAhead(path, {1.0, 0.8}, 0.5).isApprox(Eigen::Vector2d(1.0, 1.0), 1e-9));
}

// The walk along a path: the base heads for the look-ahead point, its heading towards the object within the view
// offset of the walk's direction, the lateral speed bounded by scaling the whole velocity.
TEST(PathWalk, HeadsTowardsTheObjectWithinTheViewOffsetAndBoundsTheSideStep) {
  sag::behavior::PathWalkParams p;
  // Walking ahead, the object 90 deg left: the heading turns 45 deg (the bound) left, full speed forward.
  auto c = sag::behavior::pathWalkCommand(p, {0.6, 0}, {0, 2});
  EXPECT_NEAR(c.heading_error, p.max_view_offset_rad, 1e-9);
  EXPECT_NEAR(c.yaw_rate, std::min(p.max_yaw_rate, p.heading_gain * p.max_view_offset_rad), 1e-9);
  EXPECT_NEAR(c.vx, p.speed_mps, 1e-9);
  EXPECT_NEAR(c.vy, 0, 1e-9);
  // Walking to the left, the object ahead: a side step at the lateral bound, the heading turning towards the walk.
  c = sag::behavior::pathWalkCommand(p, {0, 0.6}, {2, 0});
  EXPECT_NEAR(c.vy, p.max_vy_mps, 1e-9);
  EXPECT_NEAR(c.vx, 0, 1e-9);
  EXPECT_NEAR(c.heading_error, M_PI / 2 - p.max_view_offset_rad, 1e-9);
  // Obliquely: the velocity's direction is kept.
  c = sag::behavior::pathWalkCommand(p, {0.6, 0.6}, {0.6, 0.6});
  EXPECT_NEAR(c.vx, c.vy, 1e-9);
  EXPECT_LE(c.vy, p.max_vy_mps + 1e-9);
}

// A wall 2 m ahead hides the floor behind it (seen: a disc of floor 4 m about the robot, less the wall's shadow).
// The best place to look from next is beside the wall, where the shadow is in view, not straight back or ahead
// against the wall; and it sees more of the unseen than the robot's own place.
TEST(Vantage, TheBestPlaceToLookFromSeesBehindTheWall) {
  ObstacleMap map;
  const Eigen::Vector3d cam(0, 0, 1.0);
  for (double a = -M_PI; a < M_PI; a += 0.01) {
    for (double r = 0.3; r <= 3.9; r += 0.05) {
      const Eigen::Vector3d floor(r * std::cos(a), r * std::sin(a), 0);
      const double y_at_wall = floor.x() > 2.0 ? 2.0 * std::tan(a) : 1e9;
      if (std::fabs(y_at_wall) < 0.8) {  // behind the wall: the ray ends on it
        map.addPoint(cam, {2.0, y_at_wall, 0.5});
        map.addPoint(cam, {2.0, y_at_wall, 0.3});
        break;
      }
      map.addPoint(cam, floor);
    }
  }
  GridPlanner planner(map);
  planner.inflate(map);
  VantageFinder finder(map);
  Vantages v;
  finder.rank(map, planner, {0, 0}, {0, 0}, nullptr, 0, v);
  ASSERT_GT(v.count, 0);
  const Vantage best = v.best[0];
  EXPECT_GT(std::fabs(best.xy.y()), 1.0) << best.xy.transpose();  // beside the wall
  EXPECT_GT(best.xy.x(), 0.0) << best.xy.transpose();               // not behind the robot
  EXPECT_GT(best.unseen, 10 * std::max(1, finder.unseenInView(map, {0, 0}, {0, 0})));
  // Having been there, the next best is elsewhere.
  const VantageParams p;
  finder.rank(map, planner, {0, 0}, {0, 0}, &best.xy, 1, v);
  ASSERT_GT(v.count, 0);
  EXPECT_GT((v.best[0].xy - best.xy).norm(), p.visited_m);
}
