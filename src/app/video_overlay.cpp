#include "app/video_overlay.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sag::app {

namespace {
constexpr double kDegToRad = M_PI / 180.0;

// Free-camera axes in the world (mjv_updateCamera): forward, up, right = forward x up.
void cameraAxes(const sim::FreeView& v, Eigen::Vector3d& f, Eigen::Vector3d& up, Eigen::Vector3d& right) {
  const double ca = std::cos(v.azimuth_deg * kDegToRad), sa = std::sin(v.azimuth_deg * kDegToRad);
  const double ce = std::cos(v.elevation_deg * kDegToRad), se = std::sin(v.elevation_deg * kDegToRad);
  f = Eigen::Vector3d(ce * ca, ce * sa, se);
  up = Eigen::Vector3d(-se * ca, -se * sa, ce);
  right = f.cross(up);
}

// Lines of text in white on a box darkened to 40 %, the box's top-left corner at (x0, y0) or, with
// from_bottom, its bottom-left corner at (x0, y0). scale: cv::putText font scale.
void drawTextBox(cv::Mat& img, const char* const* lines, int n, int x0, int y0, double scale, bool from_bottom) {
  if (n <= 0) return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thick = std::max(1, static_cast<int>(std::lround(1.6 * scale)));
  const int pad = std::max(3, static_cast<int>(std::lround(8 * scale)));
  int base = 0, text_w = 0;
  const cv::Size one = cv::getTextSize("Hg", font, scale, thick, &base);
  const int line_h = one.height + base + pad / 2;
  for (int i = 0; i < n; ++i) {
    if (!lines[i]) continue;
    int b = 0;
    text_w = std::max(text_w, cv::getTextSize(lines[i], font, scale, thick, &b).width);
  }
  const int box_w = text_w + 2 * pad, box_h = n * line_h + pad;
  const int top = from_bottom ? y0 - box_h : y0;
  const cv::Rect box = cv::Rect(x0, top, box_w, box_h) & cv::Rect(0, 0, img.cols, img.rows);
  if (box.area() > 0) {
    cv::Mat roi = img(box);
    roi.convertTo(roi, -1, 0.4, 0.0);  // in place: dark and translucent
  }
  for (int i = 0; i < n; ++i) {
    if (!lines[i]) continue;
    const cv::Point org(x0 + pad, top + pad / 2 + i * line_h + one.height + pad / 4);
    cv::putText(img, lines[i], org, font, scale, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
  }
}
}  // namespace

// ---------------------------------------------------------------------------------------------------------

sim::FreeView framePoints(std::span<const FramePoint> points, const sim::FreeView& base_view, double fovy_deg,
                          double aspect, double max_distance_m) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  int n = 0;
  for (const FramePoint& fp : points) {
    if (!fp.p.allFinite()) continue;
    lo = lo.cwiseMin(fp.p);
    hi = hi.cwiseMax(fp.p);
    ++n;
  }
  if (n == 0 || !(fovy_deg > 0 && fovy_deg < 180) || !(aspect > 0)) return base_view;
  sim::FreeView v = base_view;
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  for (int i = 0; i < 3; ++i) v.lookat[i] = c[i];

  Eigen::Vector3d f, up, right;
  cameraAxes(v, f, up, right);
  // A sphere (centre at depth z, offset x from the axis, radius rho) lies inside the frustum plane of half
  // angle alpha when its distance to the plane, z sin(alpha) - |x| cos(alpha), is at least rho. Depth
  // z = distance + r.f (r from lookat) then gives the smallest distance for each side of the frustum.
  const double av = 0.5 * fovy_deg * kDegToRad;
  const double ah = std::atan(std::tan(av) * aspect);
  double need = 0;
  for (const FramePoint& fp : points) {
    if (!fp.p.allFinite()) continue;
    const Eigen::Vector3d r = fp.p - c;
    const double rho = std::max(0.0, fp.margin_m);
    const double dh = (std::abs(r.dot(right)) * std::cos(ah) + rho) / std::sin(ah);
    const double dv = (std::abs(r.dot(up)) * std::cos(av) + rho) / std::sin(av);
    need = std::max(need, std::max(dh, dv) - r.dot(f));
  }
  v.distance = std::max(base_view.distance, std::min(need, max_distance_m));
  return v;
}

sim::FreeView frameBoth(const Eigen::Vector3d& robot, const Eigen::Vector3d& object, const sim::FreeView& base_view,
                        double fovy_deg, double aspect, std::span<const Eigen::Vector3d> extra,
                        const FramingOptions& options) {
  FramePoint pts[2 + kMaxFrameExtra];
  int n = 0;
  pts[n++] = {robot, options.robot_margin_m};
  pts[n++] = {object, options.point_margin_m};
  for (size_t i = 0; i < extra.size() && i < static_cast<size_t>(kMaxFrameExtra); ++i)
    pts[n++] = {extra[i], options.point_margin_m};
  return framePoints(std::span<const FramePoint>(pts, n), base_view, fovy_deg, aspect, options.max_distance_m);
}

const sim::FreeView& ViewFramer::update(double t_s, const sim::FreeView& target) {
  if (!started_ || !(tau_ > 0)) {
    view_ = target;
    started_ = true;
    t_last_ = t_s;
    return view_;
  }
  const double dt = t_s - t_last_;
  t_last_ = t_s;
  const double a = dt > 0 ? 1.0 - std::exp(-dt / tau_) : 0.0;
  for (int i = 0; i < 3; ++i) view_.lookat[i] += a * (target.lookat[i] - view_.lookat[i]);
  view_.distance += a * (target.distance - view_.distance);
  view_.azimuth_deg = target.azimuth_deg;
  view_.elevation_deg = target.elevation_deg;
  return view_;
}

// ---------------------------------------------------------------------------------------------------------

bool addForceArrow(sim::ViewMarkers& markers, const Eigen::Vector3d& point_world, const Eigen::Vector3d& force_world_N,
                   double m_per_N, double max_length_m) {
  const double f = force_world_N.norm();
  if (!point_world.allFinite() || !std::isfinite(f) || f < 0.05) return true;
  const double len = std::min(f * m_per_N, max_length_m);
  const Eigen::Vector3d tail = point_world - force_world_N * (len / f);
  const float rgba[4] = {1.0f, 0.35f, 0.05f, 1.0f};  // orange-red: nothing in the arena has it
  return markers.addArrow(tail.data(), point_world.data(), rgba, 0.02);
}

void drawCaption(std::vector<uint8_t>& rgb, int w, int h, const char* const* lines, int n) {
  if (w <= 0 || h <= 0 || rgb.size() != 3 * static_cast<size_t>(w) * h)
    throw std::invalid_argument("drawCaption: buffer is not " + std::to_string(w) + "x" + std::to_string(h) + "x3");
  cv::Mat img(h, w, CV_8UC3, rgb.data());
  const int margin = std::max(4, h / 90);
  drawTextBox(img, lines, n, margin, margin, h / 1200.0, false);
}

// ---------------------------------------------------------------------------------------------------------

ContactSheet::ContactSheet(int thumb_width) : thumb_w_(std::max(16, thumb_width)) {}

void ContactSheet::add(const std::vector<uint8_t>& rgb, int w, int h, double t_s, const std::string& label) {
  if (w <= 0 || h <= 0 || rgb.size() != 3 * static_cast<size_t>(w) * h)
    throw std::invalid_argument("ContactSheet::add: buffer is not " + std::to_string(w) + "x" + std::to_string(h) +
                                "x3");
  if (thumbs_.empty()) thumb_h_ = std::max(1, static_cast<int>(std::lround(double(thumb_w_) * h / w)));
  Thumb th{std::vector<uint8_t>(3 * static_cast<size_t>(thumb_w_) * thumb_h_), t_s, label};
  const cv::Mat src(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat dst(thumb_h_, thumb_w_, CV_8UC3, th.rgb.data());
  cv::resize(src, dst, dst.size(), 0, 0, w >= thumb_w_ ? cv::INTER_AREA : cv::INTER_LINEAR);
  thumbs_.push_back(std::move(th));
}

void ContactSheet::sheetSize(int columns, int* width, int* height) const {
  const int n = size();
  const int cols = n == 0 ? 0 : std::clamp(columns, 1, n);
  const int rows = n == 0 ? 0 : (n + cols - 1) / cols;
  if (width) *width = n == 0 ? 0 : cols * thumb_w_ + (cols + 1) * kPad;
  if (height) *height = n == 0 ? 0 : rows * thumb_h_ + (rows + 1) * kPad;
}

bool ContactSheet::write(const std::string& png_path, int columns, std::string* error) const {
  if (thumbs_.empty()) {
    if (error) *error = "contact sheet: no snapshots";
    return false;
  }
  int W = 0, H = 0;
  sheetSize(columns, &W, &H);
  const int cols = std::clamp(columns, 1, size());
  cv::Mat sheet(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double scale = thumb_h_ / 450.0;  // ~ 1/11 of the thumbnail's height per line
  for (int i = 0; i < size(); ++i) {
    const Thumb& th = thumbs_[i];
    const int x = kPad + (i % cols) * (thumb_w_ + kPad), y = kPad + (i / cols) * (thumb_h_ + kPad);
    cv::Mat roi = sheet(cv::Rect(x, y, thumb_w_, thumb_h_));
    cv::Mat(thumb_h_, thumb_w_, CV_8UC3, const_cast<uint8_t*>(th.rgb.data())).copyTo(roi);
    char tag[160];
    if (i < 26) std::snprintf(tag, sizeof(tag), "(%c) t = %.1f s", 'a' + i, th.t_s);
    else std::snprintf(tag, sizeof(tag), "(%d) t = %.1f s", i + 1, th.t_s);
    const char* lines[2] = {tag, th.label.c_str()};
    const int m = std::max(3, thumb_h_ / 60);
    drawTextBox(roi, lines, th.label.empty() ? 1 : 2, m, thumb_h_ - m, scale, true);
  }
  cv::Mat bgr;
  cv::cvtColor(sheet, bgr, cv::COLOR_RGB2BGR);  // OpenCV writes BGR
  bool ok = false;
  try {
    ok = cv::imwrite(png_path, bgr);
  } catch (const cv::Exception& e) {
    if (error) *error = "contact sheet (" + png_path + "): " + e.what();
    return false;
  }
  if (!ok && error) *error = "contact sheet: cannot write " + png_path;
  return ok;
}

// ---------------------------------------------------------------------------------------------------------

SnapshotPicker::SnapshotPicker(const SnapshotPolicy& policy) : p_(policy) {
  p_.max_total = std::max(0, p_.max_total);
  p_.max_fill = std::clamp(p_.max_fill, 0, p_.max_total);
  fill_period_ = p_.max_fill > 0 ? std::max(0.0, p_.duration_s) / p_.max_fill : INFINITY;
}

bool SnapshotPicker::mark(double t_s, const char* label) {
  if (pending_ || t_s - last_event_t_ < p_.min_separation_s || count_ >= p_.max_total) {
    ++dropped_;
    return false;
  }
  pending_ = true;
  last_event_t_ = t_s;
  std::snprintf(pending_label_, sizeof(pending_label_), "%s", label ? label : "");
  return true;
}

bool SnapshotPicker::due(double t_s) const {
  if (pending_) return true;
  return count_ < p_.max_total && fills_ < p_.max_fill && next_fill_ < p_.max_fill &&
         t_s + 1e-9 >= next_fill_ * fill_period_;
}

void SnapshotPicker::taken(double t_s) {
  if (pending_) pending_ = false;
  else ++fills_;
  ++count_;
  // Fill-ins closer than min_separation_s after this snapshot (and any already passed) are skipped.
  while (next_fill_ < p_.max_fill && next_fill_ * fill_period_ < t_s + p_.min_separation_s) ++next_fill_;
}

}  // namespace sag::app
