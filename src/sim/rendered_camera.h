// RenderedCamera: the eye-in-hand camera as the run loop uses it, a CameraSensor whose frames are rendered on
// render threads while the physics runs on.
//
// Why it can: the camera has latency (one frame, 33 ms, by default), so the frame captured at t is needed only
// at t + latency. At capture the physics thread takes the scene (CameraScene::update: mjv_updateScene, no GL,
// ~0.1 ms) and queues it; a render thread draws it (its own Renderer and GL context), reads it back and adds the
// sensor's noise; the physics thread waits for it only at its delivery time. The frame is handed over at its
// fixed simulated time and its noise comes from its own number, so a run is the same whatever the threads'
// timing and whatever their number (tests/test_rendered_camera.cpp). Dropped frames are never rendered.
// threads = 0 renders on the calling thread at capture (the reference the threaded form must equal).
//
// Sizes are fixed at construction (a scene per ring slot, the sensor's ring); capture() and deliver()
// allocate nothing. A render thread's failure is rethrown (std::runtime_error) by the next capture()/deliver().
#pragma once
#include <mujoco/mujoco.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/camera_sensor.h"
#include "sim/frame_source.h"
#include "sim/renderer.h"

namespace sag::sim {

class RenderedCamera : public FrameSource {
 public:
  // m must outlive this. cam_id: the model camera; width x height: the image; threads: render threads (0:
  // render on the caller's thread); textures: see CameraScene. Throws std::runtime_error if a renderer cannot
  // be made.
  RenderedCamera(const mjModel* m, int cam_id, int width, int height, int threads, const CameraSensorParams& p,
                 bool textures = true);
  ~RenderedCamera();
  RenderedCamera(const RenderedCamera&) = delete;
  RenderedCamera& operator=(const RenderedCamera&) = delete;

  bool due(double t) const override { return sensor_.due(t); }
  // At due(t): the scene of d now (mj_forward done) goes to a render thread (or is rendered now with 0
  // threads); a dropped frame is only counted.
  void capture(const mjData* d, double t) override;
  // The frame due at t, rendered and developed (waits for its render thread), or nullptr. Valid until the
  // next capture().
  const CameraFrame* deliver(double t) override;

  const CameraSensor& sensor() const { return sensor_; }
  int threads() const { return n_threads_; }
  const char* backend() const { return backend_.c_str(); }
  // Render thread 0's renderer: on a GPU, and its GL_RENDERER string (sim::Renderer).
  bool gpu() const { return gpu_; }
  const std::string& device() const { return device_; }
  // Render (draw + read back + noise) time of each frame handed out or overwritten so far [ms]. Reserved for
  // reserve_frames frames (reserveTimings); past that, recording allocates.
  const std::vector<double>& renderMs() const { return render_ms_; }
  void reserveTimings(size_t frames) { render_ms_.reserve(frames); }
  // Wall time the physics thread spent waiting for frames [s].
  double waitedS() const { return waited_s_; }

 private:
  enum class JobState { Free, Queued, Busy, Done };
  struct Job {
    std::unique_ptr<CameraScene> scene;
    JobState state = JobState::Free;
    double ms = 0;
  };
  void worker(int index);
  void render(Renderer& r, int slot);  // draws jobs_[slot] into the sensor's slot and develops it
  void waitDone(int slot);             // the physics thread: until jobs_[slot] is done (rethrows a failure)
  void finish(int slot);               // the physics thread: records its time, frees it

  const mjModel* m_;
  int cam_id_, width_, height_, n_threads_;
  CameraSensor sensor_;
  std::vector<Job> jobs_;                   // one per sensor ring slot
  std::unique_ptr<Renderer> own_renderer_;  // threads = 0
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable work_cv_, done_cv_;
  std::vector<int> queue_;  // slots to render, FIFO ring of capacity ringSize()
  int q_head_ = 0, q_count_ = 0;
  int ready_ = 0;           // render threads with a renderer
  bool stop_ = false;
  std::string error_;       // a render thread's failure
  std::string backend_ = "none", device_;
  bool gpu_ = false;
  std::vector<double> render_ms_;
  double waited_s_ = 0;
};

}  // namespace sag::sim
