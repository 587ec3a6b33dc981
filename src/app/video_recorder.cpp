#include "app/video_recorder.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace sag::app {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }
}  // namespace

void composeInset(std::vector<uint8_t>& frame, int fw, int fh, const uint8_t* cam_rgb, int cw, int ch) {
  if (!cam_rgb || cw <= 0 || ch <= 0) return;
  cv::Mat dst(fh, fw, CV_8UC3, frame.data());
  cv::Mat src(ch, cw, CV_8UC3, const_cast<uint8_t*>(cam_rgb));
  const int ih = fh / 3, iw = ih * cw / ch;
  cv::Mat roi = dst(cv::Rect(fw - iw - 8, 8, iw, ih));
  cv::resize(src, roi, roi.size(), 0, 0, cv::INTER_AREA);
  cv::rectangle(dst, cv::Rect(fw - iw - 9, 7, iw + 2, ih + 2), cv::Scalar(255, 255, 255), 1);
}

VideoRecorder::VideoRecorder(const mjModel* m, int width, int height, double fps, bool thread, int sheet_thumb_width)
    : m_(m), width_(width), height_(height), fps_(fps), thread_on_(thread), sheet_(sheet_thumb_width), slots_(kSlots) {
  if (!m) throw std::invalid_argument("VideoRecorder: null mjModel");
  for (Slot& s : slots_) s.scene = std::make_unique<sim::ViewScene>(m);
  frame_.resize(3 * static_cast<size_t>(width) * height);
}

VideoRecorder::~VideoRecorder() {
  if (open_) close();
}

bool VideoRecorder::open(const std::string& path, std::string* error, const std::string& preset) {
  if (open_) return true;
  if (!thread_on_) {
    own_renderer_ = std::make_unique<sim::Renderer>(m_, width_, height_);
    describe(*own_renderer_);
  }
  if (!writer_.open(path, width_, height_, fps_, &error_, preset)) {
    if (error) *error = error_;
    own_renderer_.reset();
    return false;
  }
  open_ = true;
  if (thread_on_) {
    thread_ = std::thread([this] { worker(); });
    std::unique_lock<std::mutex> lock(mu_);
    free_cv_.wait(lock, [this] { return ready_ || !error_.empty(); });  // the renderer is made (or not)
  }
  return true;
}

void VideoRecorder::submit(const mjData* d, const VideoFrameInput& in) {
  if (!open_ || !in.view) return;
  Slot& s = slots_[next_submit_];
  if (thread_on_) {
    std::unique_lock<std::mutex> lock(mu_);
    if (s.state != SlotState::Free) {
      const auto w0 = Clock::now();
      free_cv_.wait(lock, [&] { return s.state == SlotState::Free || !error_.empty(); });
      waited_s_ += 1e-3 * msSince(w0);
    }
    if (!error_.empty()) return;  // the video thread has ended: no more frames
  }
  // The slot is the physics thread's until queued.
  s.scene->update(d, *in.view, in.markers);
  s.t_s = in.t_s;
  s.inset_w = s.inset_h = 0;
  if (in.inset && !in.inset->rgb.empty()) {
    s.inset_w = in.inset->width;
    s.inset_h = in.inset->height;
    s.inset_rgb.assign(in.inset->rgb.begin(), in.inset->rgb.end());
  }
  s.has_det = in.detection != nullptr;
  if (in.detection) s.det = *in.detection;
  std::snprintf(s.caption, sizeof(s.caption), "%s", in.caption ? in.caption : "");
  s.snapshot = in.snapshot_label != nullptr;
  std::snprintf(s.label, sizeof(s.label), "%s", in.snapshot_label ? in.snapshot_label : "");
  next_submit_ = (next_submit_ + 1) % kSlots;
  if (!thread_on_) {
    draw(*own_renderer_, s);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    s.state = SlotState::Queued;
  }
  work_cv_.notify_one();
}

void VideoRecorder::draw(sim::Renderer& r, Slot& s) {
  const auto t0 = Clock::now();
  r.renderView(*s.scene, width_, height_, frame_);
  if (s.inset_w > 0) {
    if (s.has_det) vision::drawDetection(s.inset_rgb.data(), s.inset_w, s.inset_h, s.det);
    composeInset(frame_, width_, height_, s.inset_rgb.data(), s.inset_w, s.inset_h);
  }
  const char* lines[] = {s.caption};
  drawCaption(frame_, width_, height_, lines, 1);
  if (s.snapshot) sheet_.add(frame_, width_, height_, s.t_s, s.label);
  writer_.write(frame_);
  frame_ms_.push_back(msSince(t0));
}

void VideoRecorder::describe(const sim::Renderer& r) {
  backend_ = std::string(r.backend()) + (r.gpu() ? "-gpu" : "");
  device_ = r.device();
}

void VideoRecorder::worker() {
  std::unique_ptr<sim::Renderer> renderer;
  try {
    renderer = std::make_unique<sim::Renderer>(m_, width_, height_);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    error_ = std::string("the video's renderer: ") + e.what();
    free_cv_.notify_all();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    describe(*renderer);
    ready_ = true;
  }
  free_cv_.notify_all();
  for (int next = 0;; next = (next + 1) % kSlots) {  // the slots in the order they were filled
    Slot& s = slots_[next];
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_cv_.wait(lock, [&] { return s.state == SlotState::Queued || stop_; });
      if (s.state != SlotState::Queued) return;  // stopped with nothing left (close() queues nothing more)
      s.state = SlotState::Busy;
    }
    try {
      draw(*renderer, s);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::string("the video's frame at t = ") + std::to_string(s.t_s) + " s: " + e.what();
      s.state = SlotState::Free;
      free_cv_.notify_all();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      s.state = SlotState::Free;
    }
    free_cv_.notify_all();
  }
}

bool VideoRecorder::close() {
  if (!open_) return false;
  if (thread_.joinable()) {
    {
      // Stop once the queued frames are drawn: the worker takes slots in order and returns at the first free one.
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    work_cv_.notify_all();
    thread_.join();
  }
  own_renderer_.reset();
  open_ = false;
  const bool ok = writer_.close();
  return ok && error_.empty();
}

}  // namespace sag::app
