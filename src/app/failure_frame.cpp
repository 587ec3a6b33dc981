#include "app/failure_frame.h"

#include <cstdio>
#include <exception>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/run_video.h"
#include "sim/renderer.h"

namespace sag::app {

namespace {
constexpr int kWidth = 640, kHeight = 360;

void caption(cv::Mat& bgr, const std::string& text, int y) {
  cv::putText(bgr, text, cv::Point(8, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(bgr, text, cv::Point(8, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}
}  // namespace

bool writeFailureFrame(const std::string& png_path, const Scenario& s, const mjModel* m, const mjData* d,
                       const TickRecord& last, const std::string& reason, std::string* error) {
  try {
    sim::Renderer renderer(m, kWidth, kHeight);
    const sim::FreeView view =
        framedView(s, m->vis.global.fovy, last.state.base_pos, last.object_truth_world, last.people);
    std::vector<uint8_t> rgb;
    renderer.renderView(d, view, kWidth, kHeight, rgb);
    cv::Mat image(kHeight, kWidth, CV_8UC3, rgb.data()), bgr;
    cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
    char head[160];
    std::snprintf(head, sizeof(head), "t = %.1f s   %s", last.t_s, last.robot.phase[0] ? last.robot.phase : "");
    caption(bgr, head, 18);
    // The reason over two lines at most (about 85 characters each at this size).
    caption(bgr, reason.substr(0, 85), kHeight - 26);
    if (reason.size() > 85) caption(bgr, reason.substr(85, 85), kHeight - 8);
    if (!cv::imwrite(png_path, bgr)) {
      if (error) *error = "cannot write " + png_path;
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
}

}  // namespace sag::app
