// The Approach's obstacle map and path (robot/navigation/, issue 27): what a camera's points put in the map and
// what rays clear, and A* around obstacles checked against an independent Dijkstra on the same grown grid.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>

#include "robot/navigation/grid_planner.h"
#include "robot/navigation/obstacle_map.h"

using namespace sag::navigation;

namespace {

// A wall of obstacle points from (x, y0) to (x, y1), 0.5 m tall, seen from a camera (at 1 m height at the origin).
void seeWall(ObstacleMap& map, double x, double y0, double y1, const Eigen::Vector3d& cam = {0, 0, 1.0}) {
  for (double y = y0; y <= y1; y += 0.02) {
    for (double z = 0.1; z <= 0.5; z += 0.1) map.addPoint(cam, Eigen::Vector3d(x, y, z));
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

// Points on an obstacle mark their cells; floor points do not, and the rays to them clear the cells they pass
// low over; an obstacle seen three times is not cleared by one low ray, only once its evidence is spent.
TEST(ObstacleMap, ObstaclesMarkTheirCellsAndTheFloorBehindClearsThem) {
  ObstacleMap map;
  const Eigen::Vector3d cam(0, 0, 1.0);
  map.addPoint(cam, Eigen::Vector3d(2.0, 0.0, 0.0));  // the floor
  EXPECT_FALSE(map.occupiedAt({2.0, 0.0}));
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));  // a box's face
  EXPECT_TRUE(map.occupiedAt({1.5, 0.0}));
  EXPECT_EQ(map.occupiedCount(), 1);
  map.addPoint(cam, Eigen::Vector3d(1.0, 0.0, 1.2));  // above the trunk: nothing
  EXPECT_EQ(map.occupiedCount(), 1);
  // Seen three times (evidence 9 of the bound 12), then the box moves away: the floor 0.17 m behind it, seen
  // through its cell at 0.1 m height, clears it after 7 rays (9 - 7 = 2 < 3), not before.
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));
  map.addPoint(cam, Eigen::Vector3d(1.5, 0.0, 0.3));
  for (int k = 0; k < 6; ++k) {
    map.addPoint(cam, Eigen::Vector3d(1.67, 0.0, 0.0));
    EXPECT_TRUE(map.occupiedAt({1.5, 0.0})) << k;
  }
  map.addPoint(cam, Eigen::Vector3d(1.67, 0.0, 0.0));
  EXPECT_FALSE(map.occupiedAt({1.5, 0.0}));
  // A ray high over a cell says nothing of it: the cell at 0.5 m, passed at 0.75 m on the way to the floor at 2 m.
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
  EXPECT_EQ(planner.plan(map, {3.2, 0.5}, {0, -2.0}, path), PlanStatus::StartBlocked);
  EXPECT_EQ(planner.plan(map, {0, 0}, {9.0, 0}, path), PlanStatus::OutsideMap);
  EXPECT_STREQ(toString(PlanStatus::NoPath), "no path");
}
