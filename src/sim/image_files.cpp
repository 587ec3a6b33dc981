// The run folder's image files: an RGB PNG and a 16-bit depth PNG in millimetres (OpenCV's imwrite).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

#include "sim/renderer.h"

namespace sag::sim {

namespace {
// cv::imwrite with its failures (false or an exception) as one error naming the writer and the path.
void imwriteOrThrow(const char* writer, const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string(writer) + "(" + path + "): " + e.what());
  }
  if (!ok) throw std::runtime_error(std::string(writer) + ": cannot write " + path);
}
}  // namespace

void writePng(const std::string& path, const std::vector<uint8_t>& rgb, int w, int h) {
  if (w <= 0 || h <= 0 || rgb.size() != 3 * static_cast<size_t>(w) * h)
    throw std::runtime_error("writePng(" + path + "): buffer size does not match " + std::to_string(w) + "x" +
                             std::to_string(h) + "x3");
  const cv::Mat view(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);  // OpenCV writes BGR
  imwriteOrThrow("writePng", path, bgr);
}

void writeDepthPng16(const std::string& path, const std::vector<float>& depth_m, int w, int h, double far_m) {
  if (w <= 0 || h <= 0 || depth_m.size() != static_cast<size_t>(w) * h)
    throw std::runtime_error("writeDepthPng16(" + path + "): buffer size does not match " + std::to_string(w) +
                             "x" + std::to_string(h));
  // 0.1 mm below far: the far value itself went through float arithmetic.
  const double limit = std::min(far_m - 1e-4, 65.5355);
  cv::Mat mm(h, w, CV_16UC1);
  for (int r = 0; r < h; ++r) {
    uint16_t* dst = mm.ptr<uint16_t>(r);
    const float* src = depth_m.data() + static_cast<size_t>(r) * w;
    for (int c = 0; c < w; ++c) {
      const double z = src[c];
      dst[c] = (std::isfinite(z) && z > 0.0 && z < limit) ? static_cast<uint16_t>(std::lround(z * 1000.0)) : 0;
    }
  }
  imwriteOrThrow("writeDepthPng16", path, mm);
}


}  // namespace sag::sim
