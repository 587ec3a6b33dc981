#include "app/run_mcap.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

namespace sag::app {

namespace {
using Clock = std::chrono::steady_clock;
// Ring sizes: 0.5 s of samples at 1 kHz, half a second of frames at 30 Hz (34 MB), and events.
constexpr std::size_t kTicks = 512, kFrames = 16, kEvents = 1024;

long everyTicks(double rate_hz, double dt) { return std::max(1L, std::lround(1.0 / (rate_hz * dt))); }
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

RunMcap::RunMcap(const Scenario& s, const mjModel* m, const std::string& path)
    : channels_(std::make_unique<McapChannels>(s, m, path)),
      every_state_(everyTicks(s.outputs.mcap_state_rate_hz, m->opt.timestep)),
      every_tf_(everyTicks(s.outputs.mcap_tf_rate_hz, m->opt.timestep)),
      every_scene_(everyTicks(s.outputs.mcap_scene_rate_hz, m->opt.timestep)),
      camera_every_(s.outputs.mcap_camera_every),
      depth_(s.outputs.mcap_depth),
      depth_every_(s.outputs.mcap_depth_every),
      ticks_(kTicks),
      frames_(s.sim.camera_enabled && camera_every_ > 0 ? kFrames : 0),
      order_(kTicks + kFrames + kEvents) {
  for (McapTick& k : ticks_) {
    k.xpos.resize(3 * m->nbody);
    k.xquat.resize(4 * m->nbody);
  }
  thread_ = std::thread([this] { worker(); });
  pthread_setname_np(thread_.native_handle(), "sag-mcap");  // for top and perf
}

RunMcap::~RunMcap() {
  if (!closed_) close();
}

// Waits (the physics thread) until a ring has room; false when the recording failed (then nothing is queued).
bool RunMcap::waitFor(const std::size_t& used, std::size_t capacity, std::unique_lock<std::mutex>& lock) {
  auto room = [&] { return used < capacity && order_used_ < order_.size(); };
  if (failed_) return false;
  if (room()) return true;
  const auto t0 = Clock::now();
  free_cv_.wait(lock, [&] { return failed_ || room(); });
  waited_s_ += secondsSince(t0);
  return !failed_;
}

void RunMcap::push(Kind k) {
  order_[(order_head_ + order_used_++) % order_.size()] = k;
  work_cv_.notify_one();
}

void RunMcap::onTick(const Simulation& sim) {
  const TickRecord& rec = sim.record();
  const mjData* d = sim.world().data();
  const long n = tick_++;
  const bool state = n % every_state_ == 0, tf = n % every_tf_ == 0, scene = n % every_scene_ == 0;
  const bool detection = rec.robot.perception.new_frame;
  if (state || tf || scene || detection) {  // most ticks: nothing to record, no lock taken
    std::unique_lock<std::mutex> lock(mu_);
    if (waitFor(tick_used_, ticks_.size(), lock)) {
      McapTick& k = ticks_[(tick_head_ + tick_used_) % ticks_.size()];
      lock.unlock();  // the slot is the physics thread's until it is pushed
      k.rec = rec;
      std::copy(d->xpos, d->xpos + k.xpos.size(), k.xpos.begin());
      std::copy(d->xquat, d->xquat + k.xquat.size(), k.xquat.begin());
      k.state = state, k.tf = tf, k.scene = scene, k.detection = detection;
      lock.lock();
      ++tick_used_;
      push(Kind::Tick);
    }
  }
  if (!sim.frameDelivered() || frames_.empty() || frames_seen_ % camera_every_ != 0) {
    frames_seen_ += sim.frameDelivered();
    return;
  }
  const bool with_depth = depth_ && (frames_seen_++ / camera_every_) % depth_every_ == 0;
  std::unique_lock<std::mutex> lock(mu_);
  if (!waitFor(frame_used_, frames_.size(), lock)) return;
  const sim::RgbdFrame& image = sim.lastFrame();
  McapFrame& f = frames_[(frame_head_ + frame_used_) % frames_.size()];
  lock.unlock();
  f.t_s = rec.t_s;
  f.stamp_s = sim.lastFrameStamp();
  f.image.width = image.width;
  f.image.height = image.height;
  f.image.rgb.assign(image.rgb.begin(), image.rgb.end());  // no allocation after the first frames
  f.with_depth = with_depth;
  if (with_depth) f.image.depth_m.assign(image.depth_m.begin(), image.depth_m.end());
  lock.lock();
  ++frame_used_;
  push(Kind::Frame);
}

void RunMcap::event(double t_s, const std::string& json_line) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!waitFor(events_used_, kEvents, lock)) return;
  ++events_used_;
  events_.emplace_back(t_s, json_line);
  push(Kind::Event);
}

// The recording thread: the queue in order, each item written outside the lock.
void RunMcap::worker() {
  // Below the physics, camera and video threads (nice 10, Linux's per-thread niceness): on a busy machine the
  // recording takes what they leave, its ring absorbing the bursts, instead of slowing the run's critical path.
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    work_cv_.wait(lock, [&] { return stop_ || order_used_ > 0; });
    if (order_used_ == 0) return;  // stopped, and everything written
    const Kind kind = order_[order_head_];
    std::pair<double, std::string> ev;
    if (kind == Kind::Event) ev = std::move(events_.front());
    lock.unlock();
    const auto t0 = Clock::now();
    std::string err;
    try {
      if (!failed_) {
        if (kind == Kind::Tick) channels_->tick(ticks_[tick_head_]);
        else if (kind == Kind::Frame) channels_->frame(frames_[frame_head_]);
        else channels_->event(ev.first, ev.second);
      }
    } catch (const std::exception& e) {
      err = e.what();
    }
    write_ms_ += secondsSince(t0) * 1e3;
    lock.lock();
    if (!err.empty() && !failed_) {
      failed_ = true;
      error_ = err;
    }
    if (kind == Kind::Tick) tick_head_ = (tick_head_ + 1) % ticks_.size(), --tick_used_;
    else if (kind == Kind::Frame) frame_head_ = (frame_head_ + 1) % frames_.size(), --frame_used_;
    else events_.erase(events_.begin()), --events_used_;
    order_head_ = (order_head_ + 1) % order_.size();
    --order_used_;
    free_cv_.notify_one();
  }
}

bool RunMcap::close() {
  if (closed_) return !failed_;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  work_cv_.notify_one();
  thread_.join();
  closed_ = true;
  try {
    channels_->close();
  } catch (const std::exception& e) {
    if (!failed_) error_ = e.what();
    failed_ = true;
  }
  counts_ = channels_->counts();
  return !failed_;
}

}  // namespace sag::app
