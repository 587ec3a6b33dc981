#include "robot/vision/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace sag::vision {

namespace {

void checkRange(const char* name, int lo, int hi, int max) {
  if (lo < 0 || hi < 0 || lo > max || hi > max) {
    throw std::invalid_argument(std::string("SegmentationParams: ") + name + " bounds must lie in 0.." +
                                std::to_string(max));
  }
}

void fillLut(uint8_t* lut, int lo, int hi, bool wrap) {
  for (int i = 0; i < 256; ++i) {
    const bool in = wrap ? (i >= lo || i <= hi) : (i >= lo && i <= hi);
    lut[i] = in ? 255 : 0;
  }
}

}  // namespace

std::shared_ptr<const std::vector<uint64_t>> rgbInBox(const SegmentationParams& p) {
  static std::mutex mu;
  static std::map<std::array<int, 6>, std::weak_ptr<const std::vector<uint64_t>>> made;
  const std::array<int, 6> box{p.h_min, p.h_max, p.s_min, p.s_max, p.v_min, p.v_max};
  std::lock_guard<std::mutex> lock(mu);
  if (auto t = made[box].lock()) return t;
  uint8_t lut_h[256], lut_s[256], lut_v[256];  // 255 where the channel value lies in its range
  fillLut(lut_h, p.h_min, p.h_max, p.h_min > p.h_max);  // OpenCV 8-bit hue never exceeds 179
  fillLut(lut_s, p.s_min, p.s_max, false);
  fillLut(lut_v, p.v_min, p.v_max, false);
  auto t = std::make_shared<std::vector<uint64_t>>(size_t{1} << 18, 0);
  cv::Mat rgb(256, 256, CV_8UC3), hsv;
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g) {
      uint8_t* px = rgb.ptr<uint8_t>(g);
      for (int b = 0; b < 256; ++b, px += 3) px[0] = r, px[1] = g, px[2] = b;
    }
    cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
    for (int g = 0; g < 256; ++g) {
      const uint8_t* q = hsv.ptr<uint8_t>(g);
      for (int b = 0; b < 256; ++b, q += 3) {
        if (!(lut_h[q[0]] & lut_s[q[1]] & lut_v[q[2]])) continue;
        const uint32_t i = static_cast<uint32_t>(r) << 16 | static_cast<uint32_t>(g) << 8 | static_cast<uint32_t>(b);
        (*t)[i >> 6] |= uint64_t{1} << (i & 63);
      }
    }
  }
  made[box] = t;
  return t;
}

namespace {

// Binary morphology with a k x k square of ones, anchored like OpenCV's default (offsets -k/2 .. k-1-k/2 in
// each direction), outside the image the neutral value (erosion: 255, dilation: 0; OpenCV's default border
// morphologyDefaultBorderValue() has the same effect). A square is separable: a pass along the rows into
// `rows`, then one along the columns into dst (dst may be src). Equal to cv::erode / cv::dilate.
template <bool kErode>
void morph(const cv::Mat& src, cv::Mat& rows, cv::Mat& dst, int k) {
  const int w = src.cols, h = src.rows;
  const int d0 = -(k / 2), d1 = k - 1 - k / 2;
  auto op = [](uint8_t a, uint8_t b) -> uint8_t { return kErode ? std::min(a, b) : std::max(a, b); };
  for (int v = 0; v < h; ++v) {
    const uint8_t* in = src.ptr<uint8_t>(v);
    uint8_t* out = rows.ptr<uint8_t>(v);
    std::memcpy(out, in, static_cast<size_t>(w));
    for (int d = d0; d <= d1; ++d) {
      if (d == 0) continue;
      const int u0 = std::max(0, -d), u1 = std::min(w, w - d);
      for (int u = u0; u < u1; ++u) out[u] = op(out[u], in[u + d]);
    }
  }
  for (int v = 0; v < h; ++v) {
    uint8_t* out = dst.ptr<uint8_t>(v);
    std::memcpy(out, rows.ptr<uint8_t>(v), static_cast<size_t>(w));
    for (int d = d0; d <= d1; ++d) {
      if (d == 0 || v + d < 0 || v + d >= h) continue;
      const uint8_t* in = rows.ptr<uint8_t>(v + d);
      for (int u = 0; u < w; ++u) out[u] = op(out[u], in[u]);
    }
  }
}

// Uniform bins over [lo, hi] (values outside are clamped to the end bins); monotonic in the value.
struct DepthBins {
  float lo = 0, scale = 0;
  int last = 0;
  DepthBins(float lo_m, float hi_m, int bins)
      : lo(lo_m), scale(hi_m > lo_m ? static_cast<float>(bins) / (hi_m - lo_m) : 0.0f), last(bins - 1) {}
  int operator()(float d) const { return std::min(last, std::max(0, static_cast<int>((d - lo) * scale))); }
};

// Exact median of buf[0..n) (n > 0), given hist, the histogram of those values over `bins`; reorders buf.
// The histogram locates the bins of the middle order statistics; std::nth_element then runs on the values
// of those bins only. O(n) with a small constant whatever the distribution: nth_element over the ~300k
// depths of a blob filling the image costs ~3 ms, this ~0.3 ms.
double median(float* buf, size_t n, const int* hist, const DepthBins& bins) {
  if (n <= 64) {
    float* mid = buf + n / 2;
    std::nth_element(buf, mid, buf + n);
    return n % 2 ? *mid : 0.5 * (static_cast<double>(*mid) + *std::max_element(buf, mid));
  }
  // Order statistics k_lo <= k_hi (equal for odd n); their bins b_lo <= b_hi; `below` values precede b_lo.
  const size_t k_hi = n / 2, k_lo = (n - 1) / 2;
  size_t below = 0, cum = 0;
  int b_lo = -1, b_hi = -1;
  for (int b = 0; b <= bins.last && b_hi < 0; ++b) {
    if (b_lo < 0 && cum + hist[b] > k_lo) b_lo = b, below = cum;
    if (cum + hist[b] > k_hi) b_hi = b;
    cum += hist[b];
  }
  // The values of bins b_lo..b_hi to the front: the bin map is monotonic, so these are exactly the order
  // statistics below .. below + m - 1. One unsigned comparison tests b_lo <= b <= b_hi: a single,
  // well-predicted branch (two signed ones mispredict on every other sample of a wide depth spread).
  const unsigned span = static_cast<unsigned>(b_hi - b_lo);
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    const float x = buf[i];
    if (static_cast<unsigned>(bins(x) - b_lo) <= span) buf[m++] = x;  // m <= i: compaction in place
  }
  float* lo_it = buf + (k_lo - below);
  std::nth_element(buf, lo_it, buf + m);
  if (k_hi == k_lo) return *lo_it;
  return 0.5 * (static_cast<double>(*lo_it) + *std::min_element(lo_it + 1, buf + m));
}

}  // namespace

ColorSegmenter::ColorSegmenter(const SegmentationParams& params, int width, int height)
    : p_(params), w_(width), h_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("ColorSegmenter: the image size must be positive");
  checkRange("hue", p_.h_min, p_.h_max, 180);
  checkRange("saturation", p_.s_min, p_.s_max, 255);
  checkRange("value", p_.v_min, p_.v_max, 255);
  if (p_.s_min > p_.s_max || p_.v_min > p_.v_max) {
    throw std::invalid_argument("SegmentationParams: s_min/v_min must not exceed s_max/v_max");
  }
  if (p_.open_px < 0 || p_.close_px < 0) throw std::invalid_argument("SegmentationParams: negative kernel size");
  if (!(p_.depth_min_m <= p_.depth_max_m)) {
    throw std::invalid_argument("SegmentationParams: depth_min_m must not exceed depth_max_m");
  }
  rgb_in_box_ = rgbInBox(p_);
  mask_.create(h_, w_, CV_8UC1);
  tmp_.create(h_, w_, CV_8UC1);
  labels_.create(h_, w_, CV_32SC1);
  mask_.setTo(0);
  // 8-connectivity: at most one component per 2 x 2 block, plus the background.
  const size_t max_labels = static_cast<size_t>((w_ + 1) / 2) * static_cast<size_t>((h_ + 1) / 2) + 1;
  for (auto* v : {&area_, &x0_, &x1_, &y0_, &y1_}) v->resize(max_labels);
  depth_buf_.resize(static_cast<size_t>(w_) * static_cast<size_t>(h_));
  col_any_.resize(static_cast<size_t>(w_));
  hist_.resize(4096);  // depth bins of the median: (depth_max - depth_min) / 4096, 2.4 mm by default
}

int ColorSegmenter::segment(const uint8_t* rgb) {
  // 1. Colour: HSV box, looked up per RGB colour (rgb_in_box_). The same pass finds the rows and columns
  // holding any selected pixel.
  std::fill(col_any_.begin(), col_any_.end(), uint8_t{0});
  const uint64_t* in_box = rgb_in_box_->data();
  int r0 = h_, r1 = -1;
  for (int v = 0; v < h_; ++v) {
    const uint8_t* px = rgb + 3 * static_cast<size_t>(v) * w_;
    uint8_t* m = mask_.ptr<uint8_t>(v);
    uint8_t* cols = col_any_.data();
    uint8_t any = 0;
    for (int u = 0; u < w_; ++u, px += 3) {
      const uint32_t i = static_cast<uint32_t>(px[0]) << 16 | static_cast<uint32_t>(px[1]) << 8 | px[2];
      const uint8_t b = static_cast<uint8_t>(-static_cast<int>((in_box[i >> 6] >> (i & 63)) & 1));  // 0 or 255
      m[u] = b;
      cols[u] |= b;
      any |= b;
    }
    if (any) {
      r0 = std::min(r0, v);
      r1 = v;
    }
  }
  if (r1 < 0) return 0;  // no pixel of the target colour
  int c0 = 0, c1 = w_ - 1;
  while (!col_any_[c0]) ++c0;
  while (!col_any_[c1]) --c1;

  // 2. Clean-up: opening, then closing, within the selected pixels' box grown by a margin. The result is
  // the same as on the whole image: the opening never adds pixels; the closing adds pixels only within
  // close_px/2 of the opened ones; and, inside a margin wider than both reaches, a treatment of the
  // margin's outer edge as "outside the image" changes nothing (see the bit-exactness test).
  const int margin = p_.open_px + p_.close_px + 2;
  const int rx = std::max(0, c0 - margin), ry = std::max(0, r0 - margin);
  roi_ = cv::Rect(rx, ry, std::min(w_ - 1, c1 + margin) - rx + 1, std::min(h_ - 1, r1 + margin) - ry + 1);
  cv::Mat mask_roi = mask_(roi_), tmp_roi = tmp_(roi_), labels_roi = labels_(roi_);  // views, no allocation
  if (p_.open_px > 1) {
    morph<true>(mask_roi, tmp_roi, mask_roi, p_.open_px);
    morph<false>(mask_roi, tmp_roi, mask_roi, p_.open_px);
  }
  if (p_.close_px > 1) {
    morph<false>(mask_roi, tmp_roi, mask_roi, p_.close_px);
    morph<true>(mask_roi, tmp_roi, mask_roi, p_.close_px);
  }

  // 3. Blobs: OpenCV labels them (its only allocations in detect(): see the header); area and box of
  // each label in one pass. Coordinates below are the image's (ROI offset added).
  const int n = cv::connectedComponents(mask_roi, labels_roi, 8, CV_32S);
  labelStats(n);
  return n;
}

void ColorSegmenter::labelStats(int n) {
  const int rx = roi_.x, ry = roi_.y;
  const cv::Mat labels_roi = labels_(roi_);
  for (int l = 1; l < n; ++l) {
    area_[l] = 0;
    x0_[l] = w_, x1_[l] = -1, y0_[l] = h_, y1_[l] = -1;
  }
  for (int v = 0; v < roi_.height; ++v) {
    const int* lab = labels_roi.ptr<int>(v);
    for (int u = 0; u < roi_.width;) {
      const int l = lab[u];
      if (!l) {
        ++u;
        continue;
      }
      const int start = u;  // a run of one label along the row: one update
      while (u < roi_.width && lab[u] == l) ++u;
      area_[l] += u - start;
      x0_[l] = std::min(x0_[l], rx + start);
      x1_[l] = std::max(x1_[l], rx + u - 1);
      y0_[l] = std::min(y0_[l], ry + v);
      y1_[l] = ry + v;  // rows are visited in order
    }
  }
}

void ColorSegmenter::describe(int best, const float* depth_m, const CameraIntrinsics& K, Detection& out) {
  // 4. Box, centre (pixel-centre convention: see the header), border flag.
  out.valid = true;
  out.bbox_x = x0_[best];
  out.bbox_y = y0_[best];
  out.bbox_w = x1_[best] - x0_[best] + 1;
  out.bbox_h = y1_[best] - y0_[best] + 1;
  out.area_px = area_[best];
  out.center_px = {out.bbox_x + 0.5 * (out.bbox_w - 1), out.bbox_y + 0.5 * (out.bbox_h - 1)};
  out.at_border = out.bbox_x == 0 || out.bbox_y == 0 || out.bbox_x + out.bbox_w == w_ ||
                  out.bbox_y + out.bbox_h == h_;

  // 5. Depth: median of the blob's valid depths inside the box (robust to holes, silhouette pixels and
  // the background seen through gaps the closing filled).
  if (depth_m) {
    size_t k = 0;
    const float lo = static_cast<float>(p_.depth_min_m), hi = static_cast<float>(p_.depth_max_m);
    const DepthBins bins(lo, hi, static_cast<int>(hist_.size()));
    std::fill(hist_.begin(), hist_.end(), 0);
    for (int v = out.bbox_y; v < out.bbox_y + out.bbox_h; ++v) {
      // Indexed by image column; the box lies inside roi_, where labels_ holds this frame's labels.
      const int* lab = labels_.ptr<int>(v);
      const float* z = depth_m + static_cast<size_t>(v) * static_cast<size_t>(w_);
      for (int u = out.bbox_x; u < out.bbox_x + out.bbox_w; ++u) {
        const float d = z[u];
        // One branch: NaN fails both comparisons; +-inf fails one unless the range is unbounded.
        if ((lab[u] == best) & (d >= lo) & (d <= hi) & (std::abs(d) < std::numeric_limits<float>::infinity())) {
          depth_buf_[k++] = d;
          ++hist_[bins(d)];
        }
      }
    }
    out.depth_samples = static_cast<int>(k);
    if (k > 0) {
      const double med = median(depth_buf_.data(), k, hist_.data(), bins);
      out.depth_m = med;
      out.p_optical = K.deproject(out.center_px.x(), out.center_px.y(), med);
      if (p_.occluder_margin_m > 0) out.occluded = occludedSide(best, depth_m, med);
      if (up_optical_.allFinite()) out.vertical_extent_m = verticalExtent(best, depth_m, K, out);
    }
  }
}

double ColorSegmenter::verticalExtent(int l, const float* depth_m, const CameraIntrinsics& K, const Detection& d) {
  // The heights of the blob's points along `up` (the median is done: depth_buf_ is free), the 10th to the 90th
  // percentile: a fifth of the points may be stray (silhouette pixels seeing the background, depth noise).
  const float lo = static_cast<float>(p_.depth_min_m), hi = static_cast<float>(p_.depth_max_m);
  const float ux = static_cast<float>(up_optical_.x() / K.fx), uy = static_cast<float>(up_optical_.y() / K.fy);
  const float uz = static_cast<float>(up_optical_.z() - up_optical_.x() * K.cx / K.fx - up_optical_.y() * K.cy / K.fy);
  size_t n = 0;
  for (int v = d.bbox_y; v < d.bbox_y + d.bbox_h; ++v) {
    const int* lab = labels_.ptr<int>(v);
    const float* z = depth_m + static_cast<size_t>(v) * static_cast<size_t>(w_);
    for (int u = d.bbox_x; u < d.bbox_x + d.bbox_w; ++u) {
      const float Z = z[u];
      // up . (Z (u - cx) / fx, Z (v - cy) / fy, Z), the pixel's point in the optical frame
      if (lab[u] == l && Z >= lo && Z <= hi) depth_buf_[n++] = Z * (ux * u + uy * v + uz);
    }
  }
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  float* b = depth_buf_.data();
  const size_t i10 = n / 10, i90 = n - 1 - n / 10;
  std::nth_element(b, b + i90, b + n);
  const float h90 = b[i90];
  std::nth_element(b, b + i10, b + i90);
  return static_cast<double>(h90 - b[i10]);
}

void ColorSegmenter::setSelfMask(const std::vector<uint8_t>& mask) {
  if (!mask.empty() && mask.size() != static_cast<size_t>(w_) * static_cast<size_t>(h_)) {
    throw std::invalid_argument("ColorSegmenter::setSelfMask: expected " + std::to_string(w_) + " x " +
                                std::to_string(h_) + " bytes, got " + std::to_string(mask.size()));
  }
  self_ = mask;
}

bool ColorSegmenter::occludedSide(int l, const float* depth_m, double depth) const {
  // Probe beyond the closing's reach, so that a probe lands on what the closing may have bridged over.
  const int reach = std::max(p_.close_px, 1) / 2 + 1;
  const float nearer_than = static_cast<float>(depth - p_.occluder_margin_m);
  int probes[4] = {0, 0, 0, 0}, nearer[4] = {0, 0, 0, 0};  // top, bottom, left, right
  auto probe = [&](int u, int v, int side) {
    if (u < 0 || v < 0 || u >= w_ || v >= h_) return;  // beyond the image: the border flag's business
    const size_t i = static_cast<size_t>(v) * static_cast<size_t>(w_) + static_cast<size_t>(u);
    if (!self_.empty() && self_[i]) {  // the robot's own gripper, too near for a depth
      ++probes[side];
      ++nearer[side];
      return;
    }
    const float d = depth_m[i];
    if (!(d > 0.0f) || !std::isfinite(d)) return;  // no depth there (out of range, a hole): unknown
    ++probes[side];
    nearer[side] += d < nearer_than;
  };
  // The first and last index in [lo, hi] whose pixel is of label l (at(i) gives its label); false if none.
  auto ends = [l](int lo, int hi, auto at, int& first, int& last) {
    first = lo;
    while (first <= hi && at(first) != l) ++first;
    if (first > hi) return false;
    last = hi;
    while (at(last) != l) --last;
    return true;
  };
  const int u0 = x0_[l], u1 = x1_[l], v0 = y0_[l], v1 = y1_[l];
  int first = 0, last = 0;
  for (int u = u0; u <= u1; ++u) {  // each column's top and bottom pixel of the blob
    if (!ends(v0, v1, [&](int v) { return labels_.at<int>(v, u); }, first, last)) continue;
    probe(u, first - reach, 0);
    probe(u, last + reach, 1);
  }
  for (int v = v0; v <= v1; ++v) {  // each row's leftmost and rightmost pixel
    const int* lab = labels_.ptr<int>(v);
    if (!ends(u0, u1, [lab](int u) { return lab[u]; }, first, last)) continue;
    probe(first - reach, v, 2);
    probe(last + reach, v, 3);
  }
  for (int side = 0; side < 4; ++side) {
    if (nearer[side] >= kOccludedMinProbes && nearer[side] >= kOccludedFraction * probes[side]) return true;
  }
  return false;
}

bool ColorSegmenter::detect(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
                            Detection& out) {
  out = Detection{};
  out.stamp_s = stamp_s;
  if (!rgb) return false;
  const int n = segment(rgb);
  int best = -1, best_area = 0;
  for (int l = 1; l < n; ++l) {  // label 0 is the background; ties keep the first in raster order
    if (area_[l] > best_area) {
      best_area = area_[l];
      best = l;
    }
  }
  if (best < 0 || best_area < p_.min_area_px) return false;
  describe(best, depth_m, K, out);
  return true;
}

void ColorSegmenter::reset(Candidates& out, double stamp_s) {
  out.count = 0;
  out.overflow = 0;
  for (Detection& d : out.det) {
    d = Detection{};
    d.stamp_s = stamp_s;
  }
}

int ColorSegmenter::detectAll(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
                              Candidates& out, const Eigen::Vector3d& up_optical) {
  up_optical_ = up_optical;
  reset(out, stamp_s);
  if (!rgb) return 0;
  return keepLargest(segment(rgb), depth_m, K, out);
}

int ColorSegmenter::describeLabels(const cv::Mat& labels, int n_labels, const float* depth_m, const CameraIntrinsics& K,
                                   double stamp_s, Candidates& out, const Eigen::Vector3d& up_optical) {
  if (labels.type() != CV_32SC1 || labels.cols != w_ || labels.rows != h_ ||
      n_labels > static_cast<int>(area_.size())) {
    throw std::invalid_argument("ColorSegmenter::describeLabels: expected CV_32SC1 labels of the image's size");
  }
  up_optical_ = up_optical;
  reset(out, stamp_s);
  labels.copyTo(labels_);  // same size and type: no allocation
  roi_ = cv::Rect(0, 0, w_, h_);
  labelStats(n_labels);
  return keepLargest(n_labels, depth_m, K, out);
}

int ColorSegmenter::keepLargest(int n, const float* depth_m, const CameraIntrinsics& K, Candidates& out) {
  // The kCapacity largest labels, largest first; an insertion keeps equal areas in label (raster) order.
  std::array<int, Candidates::kCapacity> keep{};
  int kept = 0;
  for (int l = 1; l < n; ++l) {
    if (area_[l] < p_.min_area_px) continue;
    int i = kept;
    while (i > 0 && area_[keep[i - 1]] < area_[l]) --i;
    if (i == Candidates::kCapacity) {
      ++out.overflow;
      continue;
    }
    if (kept == Candidates::kCapacity) ++out.overflow;  // the smallest kept one falls off the end
    else ++kept;
    for (int j = kept - 1; j > i; --j) keep[j] = keep[j - 1];
    keep[i] = l;
  }
  for (int i = 0; i < kept; ++i) describe(keep[i], depth_m, K, out.det[i]);
  kept_ = keep;
  out.count = kept;
  return kept;
}

void drawDetection(uint8_t* rgb, int width, int height, const Detection& det) {
  if (!rgb || !det.valid || width <= 0 || height <= 0) return;
  cv::Mat img(height, width, CV_8UC3, rgb);  // R G B order: the colours below are (R, G, B)
  const cv::Scalar colour = det.at_border ? cv::Scalar(255, 128, 0) : cv::Scalar(255, 255, 0);
  cv::rectangle(img, cv::Rect(det.bbox_x, det.bbox_y, det.bbox_w, det.bbox_h), colour, 1);
  const int u = static_cast<int>(std::lround(det.center_px.x()));
  const int v = static_cast<int>(std::lround(det.center_px.y()));
  const int arm = std::max(3, std::min(det.bbox_w, det.bbox_h) / 4);
  cv::line(img, cv::Point(u - arm, v), cv::Point(u + arm, v), colour, 1);
  cv::line(img, cv::Point(u, v - arm), cv::Point(u, v + arm), colour, 1);
}

}  // namespace sag::vision
