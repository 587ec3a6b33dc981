// The run folder's image files: an RGB PNG and a 16-bit depth PNG in millimetres (OpenCV's imwrite).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <png.h>
#include <zlib.h>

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

namespace {
// Depth [m] as 16-bit millimetres; 0 where invalid (non-finite, <= 0, at or beyond limit_m).
cv::Mat depthMm(const float* depth_m, int w, int h, double limit_m) {
  cv::Mat mm(h, w, CV_16UC1);
  for (int r = 0; r < h; ++r) {
    uint16_t* dst = mm.ptr<uint16_t>(r);
    const float* src = depth_m + static_cast<size_t>(r) * w;
    for (int c = 0; c < w; ++c) {
      const double z = src[c];
      dst[c] = (std::isfinite(z) && z > 0.0 && z < limit_m) ? static_cast<uint16_t>(std::lround(z * 1000.0)) : 0;
    }
  }
  return mm;
}
}  // namespace

void writeDepthPng16(const std::string& path, const std::vector<float>& depth_m, int w, int h, double far_m) {
  if (w <= 0 || h <= 0 || depth_m.size() != static_cast<size_t>(w) * h)
    throw std::runtime_error("writeDepthPng16(" + path + "): buffer size does not match " + std::to_string(w) +
                             "x" + std::to_string(h));
  // 0.1 mm below far: the far value itself went through float arithmetic.
  imwriteOrThrow("writeDepthPng16", path, depthMm(depth_m.data(), w, h, std::min(far_m - 1e-4, 65.5355)));
}

void encodeRgb(const uint8_t* rgb, int w, int h, const char* format, int jpeg_quality, int png_level,
               std::vector<uint8_t>& out) {
  const cv::Mat view(h, w, CV_8UC3, const_cast<uint8_t*>(rgb));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  const bool jpeg = std::string(format) == "jpeg";
  const std::vector<int> opts = jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality}
                                     : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, png_level};
  if (!cv::imencode(jpeg ? ".jpg" : ".png", bgr, out, opts)) throw std::runtime_error("encodeRgb: cannot encode");
}

// libpng itself, not cv::imencode: OpenCV has libpng try all five row filters on every row and zlib search for
// matches, 24 ms for a noisy depth frame; the "up" filter with zlib's run-length strategy takes 4.4 ms and makes the
// file 4% smaller (measured on a 640 x 480 frame of visual-servo: the sensor's noise is what no match predicts).
void encodeDepthPng16(const float* depth_m, int w, int h, int level, std::vector<uint8_t>& out) {
  const cv::Mat mm = depthMm(depth_m, w, h, 65.5355);
  out.clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("encodeDepthPng16: libpng cannot encode");
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        auto* o = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p));
        o->insert(o->end(), data, data + n);
      },
      nullptr);
  png_set_IHDR(png, info, w, h, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, 0, PNG_FILTER_UP);
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  png_set_swap(png);  // PNG's samples are big-endian
  for (int r = 0; r < h; ++r) png_write_row(png, const_cast<png_bytep>(mm.ptr<uint8_t>(r)));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
}

}  // namespace sag::sim
