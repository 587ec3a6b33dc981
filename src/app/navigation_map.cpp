#include "app/navigation_map.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace sag::app {

void NavigationTrace::onTick(const TickRecord& r) {
  if (r.t_s < next_t_) return;
  next_t_ = r.t_s + 0.1;
  est_.push_back(r.robot.base.pos.head<2>());
  truth_.push_back(r.state.base_pos.head<2>());
}

namespace {

constexpr double kPxPerM = 100;
const cv::Scalar kUnknown(200, 200, 200), kFree(255, 255, 255), kMargin(170, 205, 230), kObstacle(0, 0, 0),
    kPath(200, 80, 0), kEst(0, 160, 0), kTruth(0, 90, 0), kRoom(40, 40, 220);  // BGR

// The window of the map shown: every observed cell and the trajectory, and 0.5 m round them.
cv::Rect2d window(const navigation::ObstacleMap& map, const NavigationTrace& trace) {
  Eigen::AlignedBox2d box;
  for (int iy = 0; iy < map.cells(); ++iy) {
    for (int ix = 0; ix < map.cells(); ++ix) {
      if (map.observed(ix, iy)) box.extend(map.centre(ix, iy));
    }
  }
  for (const auto& p : trace.estimated()) box.extend(p);
  if (box.isEmpty()) box.extend(Eigen::Vector2d(-1, -1)).extend(Eigen::Vector2d(1, 1));
  const Eigen::Vector2d lo = box.min().array() - 0.5, hi = box.max().array() + 0.5;
  return {lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()};
}

void legend(cv::Mat& img) {
  const std::pair<const char*, cv::Scalar> rows[] = {
      {"obstacle", kObstacle}, {"margin (footprint + margin)", kMargin}, {"never seen", kUnknown},
      {"last path", kPath},   {"base, estimated", kEst},                {"base, true", kTruth},
      {"room bodies (true) / object seen", kRoom}};
  int y = 18;
  for (const auto& [text, colour] : rows) {
    cv::rectangle(img, cv::Point(8, y - 10), cv::Point(20, y), colour, cv::FILLED);
    cv::rectangle(img, cv::Point(8, y - 10), cv::Point(20, y), cv::Scalar(90, 90, 90), 1);
    cv::putText(img, text, cv::Point(26, y), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    y += 16;
  }
  cv::line(img, cv::Point(8, y), cv::Point(8 + static_cast<int>(kPxPerM), y), cv::Scalar(40, 40, 40), 2);
  cv::putText(img, "1 m", cv::Point(12 + static_cast<int>(kPxPerM), y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
}

}  // namespace

bool writeNavigationMap(const std::string& png_path, const navigation::Navigator& nav, const NavigationTrace& trace,
                        const Eigen::Vector3d& object_seen, const sim::RoomScene* room, std::string* error) {
  const navigation::ObstacleMap& map = nav.map();
  const navigation::GridPlanner& planner = nav.planner();
  const cv::Rect2d w = window(map, trace);
  const int width = static_cast<int>(std::ceil(w.width * kPxPerM)),
            height = static_cast<int>(std::ceil(w.height * kPxPerM));
  cv::Mat img(height, width, CV_8UC3, kUnknown);
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>((p.x() - w.x) * kPxPerM), static_cast<int>((w.y + w.height - p.y()) * kPxPerM));
  };
  const double half = 0.5 * map.params().cell_m;
  for (int iy = 0; iy < map.cells(); ++iy) {
    for (int ix = 0; ix < map.cells(); ++ix) {
      const bool occ = map.occupied(ix, iy), margin = nav.plans() > 0 && planner.blocked(ix, iy);
      if (!map.observed(ix, iy) && !margin && !occ) continue;
      const cv::Scalar& c = occ ? kObstacle : margin ? kMargin : kFree;
      const Eigen::Vector2d m = map.centre(ix, iy);
      cv::rectangle(img, px(m + Eigen::Vector2d(-half, half)), px(m + Eigen::Vector2d(half, -half)), c, cv::FILLED);
    }
  }
  if (room) {
    auto circle = [&](const Eigen::Vector3d& p, double r) {
      cv::circle(img, px(p.head<2>()), static_cast<int>(r * kPxPerM), kRoom, 1, cv::LINE_AA);
    };
    circle(room->support.pos, room->support.footprint_m);
    for (const auto& b : room->bodies) circle(b.pos, b.footprint_m);
    if (room->person.present) circle(Eigen::Vector3d(room->person.xy.x(), room->person.xy.y(), 0), 0.3);
  }
  auto polyline = [&](const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& c, int thick) {
    for (size_t i = 1; i < pts.size(); ++i) cv::line(img, px(pts[i - 1]), px(pts[i]), c, thick, cv::LINE_AA);
  };
  polyline(trace.truth(), kTruth, 1);
  polyline(trace.estimated(), kEst, 2);
  const navigation::Path& path = nav.path();
  for (int i = 1; i < path.count; ++i) cv::line(img, px(path.points[i - 1]), px(path.points[i]), kPath, 2, cv::LINE_AA);
  if (object_seen.allFinite()) cv::circle(img, px(object_seen.head<2>()), 6, kRoom, cv::FILLED, cv::LINE_AA);
  legend(img);
  bool ok = false;
  try {
    ok = cv::imwrite(png_path, img);
  } catch (const cv::Exception& e) {
    if (error) *error = e.what();
    return false;
  }
  if (!ok && error) *error = "cannot write " + png_path;
  return ok;
}

}  // namespace sag::app
