#include "sim/rendered_camera.h"

#include <chrono>
#include <stdexcept>

namespace sag::sim {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

RenderedCamera::RenderedCamera(const mjModel* m, int cam_id, int width, int height, int threads,
                               const CameraSensorParams& p, bool textures)
    : m_(m), cam_id_(cam_id), width_(width), height_(height), n_threads_(threads), sensor_(p) {
  if (!m) throw std::invalid_argument("RenderedCamera: null mjModel");
  if (cam_id < 0 || cam_id >= m->ncam)
    throw std::out_of_range("RenderedCamera: camera id " + std::to_string(cam_id) + " not in model");
  if (threads < 0 || threads > 16)
    throw std::invalid_argument("RenderedCamera: threads must be in 0..16, got " + std::to_string(threads));
  const int n = sensor_.ringSize();
  jobs_.resize(n);
  for (Job& j : jobs_) j.scene = std::make_unique<CameraScene>(m, textures);
  queue_.assign(n, -1);
  if (threads == 0) {
    own_renderer_ = std::make_unique<Renderer>(m, width, height);
    backend_ = own_renderer_->backend();
    device_ = own_renderer_->device();
    gpu_ = own_renderer_->gpu();
    return;
  }
  // Each render thread makes its own renderer: a GL context is current on one thread only.
  for (int i = 0; i < threads; ++i) threads_.emplace_back(&RenderedCamera::worker, this, i);
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [&] { return ready_ == threads || !error_.empty(); });
  if (!error_.empty()) {
    const std::string e = error_;
    stop_ = true;
    lock.unlock();
    work_cv_.notify_all();
    for (auto& t : threads_) t.join();
    throw std::runtime_error(e);
  }
}

RenderedCamera::~RenderedCamera() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  work_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void RenderedCamera::worker(int index) {
  std::unique_ptr<Renderer> r;
  try {
    r = std::make_unique<Renderer>(m_, width_, height_);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    error_ = std::string("render thread ") + std::to_string(index) + ": " + e.what();
    done_cv_.notify_all();
    return;
  }
  std::unique_lock<std::mutex> lock(mu_);
  if (index == 0) {
    backend_ = r->backend();
    device_ = r->device();
    gpu_ = r->gpu();
  }
  ++ready_;
  done_cv_.notify_all();
  for (;;) {
    work_cv_.wait(lock, [&] { return stop_ || q_count_ > 0; });
    if (stop_) break;
    const int slot = queue_[q_head_];
    q_head_ = (q_head_ + 1) % static_cast<int>(queue_.size());
    --q_count_;
    jobs_[slot].state = JobState::Busy;
    lock.unlock();
    std::string failure;
    try {
      render(*r, slot);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    lock.lock();
    if (!failure.empty() && error_.empty()) error_ = "render thread " + std::to_string(index) + ": " + failure;
    jobs_[slot].state = JobState::Done;
    done_cv_.notify_all();
  }
  lock.unlock();
  r.reset();  // its GL context is current here: free it on this thread
}

void RenderedCamera::render(Renderer& r, int slot) {
  const auto t0 = Clock::now();
  r.renderCamera(*jobs_[slot].scene, width_, height_, sensor_.image(slot));
  sensor_.develop(slot);
  jobs_[slot].ms = msSince(t0);
}

void RenderedCamera::waitDone(int slot) {
  if (n_threads_ > 0) {
    std::unique_lock<std::mutex> lock(mu_);
    if (jobs_[slot].state != JobState::Done) {
      const auto t0 = Clock::now();
      done_cv_.wait(lock, [&] { return jobs_[slot].state == JobState::Done; });
      waited_s_ += msSince(t0) * 1e-3;
    }
    if (!error_.empty()) throw std::runtime_error(error_);
  }
}

void RenderedCamera::finish(int slot) {
  Job& j = jobs_[slot];
  if (j.state == JobState::Free) return;
  render_ms_.push_back(j.ms);
  j.state = JobState::Free;  // the physics thread owns Done and Free jobs: no lock needed for this store
}

void RenderedCamera::capture(const mjData* d, double t) {
  const int old = sensor_.slotToOverwrite();
  if (old >= 0) {  // a frame never delivered: its render must end before its slot is reused
    waitDone(old);
    finish(old);
  }
  const int slot = sensor_.begin(t);
  if (slot < 0) return;  // dropped: nothing to render
  Job& j = jobs_[slot];
  j.scene->update(d, cam_id_);
  if (n_threads_ == 0) {
    render(*own_renderer_, slot);
    j.state = JobState::Done;
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!error_.empty()) throw std::runtime_error(error_);
    j.state = JobState::Queued;
    queue_[(q_head_ + q_count_) % static_cast<int>(queue_.size())] = slot;
    ++q_count_;
  }
  work_cv_.notify_one();
}

const CameraFrame* RenderedCamera::deliver(double t) {
  const int slot = sensor_.dueSlot(t);
  if (slot < 0) return nullptr;
  waitDone(slot);
  finish(slot);
  return sensor_.deliver(t);
}

}  // namespace sag::sim
