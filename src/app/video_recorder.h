// VideoRecorder: the run's video (video.mp4) and its contact sheet, drawn and encoded off the physics thread.
//
// At each video instant the physics thread takes the view (sim::ViewScene::update: mjv_updateScene and the
// markers, no GL call, ~0.1 ms), a copy of the camera inset and the caption, and queues them; the video thread
// draws the view with its own renderer and GL context, puts in the inset (with the detection box) and the
// caption, keeps the contact sheet's snapshots and pipes the frame to ffmpeg. Frames are drawn and written in
// the order they were taken, each from its own snapshot, so the video is the same whatever the threads' timing;
// nothing the robot does depends on it. When every slot of the ring is still queued or being drawn, the
// physics thread waits (waitedS()). thread = false draws at submit() on the caller's thread (the reference).
//
// Sizes are fixed at construction (kSlots scenes and inset buffers); submit() allocates nothing once the
// inset's size is known. A failure on the video thread (a renderer that cannot be made) ends the video: it is
// reported by close() and error(); the run goes on.
#pragma once

#include <mujoco/mujoco.h>

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "app/video_overlay.h"
#include "sim/renderer.h"
#include "sim/video_writer.h"
#include "robot/vision/segmentation.h"

namespace sag::app {

// What one video frame shows, as the physics thread knows it at t_s.
struct VideoFrameInput {
  double t_s = 0;
  const sim::FreeView* view = nullptr;          // the external view (required)
  const sim::ViewMarkers* markers = nullptr;    // drawn into the view (nullptr: none)
  const sim::RgbdFrame* inset = nullptr;        // the camera image in the top-right corner (nullptr/empty: none)
  const vision::Detection* detection = nullptr; // its box drawn on the inset (nullptr: none)
  const char* caption = "";                     // the top-left line
  const char* snapshot_label = nullptr;         // this frame goes into the contact sheet with this label
};

// Copies the camera image into the top-right corner of the scene frame (a 1/3-height inset).
void composeInset(std::vector<uint8_t>& frame, int fw, int fh, const uint8_t* cam_rgb, int cw, int ch);

class VideoRecorder {
 public:
  static constexpr int kSlots = 3;  // frames in flight: one drawn, two queued
  // m must outlive this. width x height: the video (even sizes); thread: draw on a video thread. Nothing is
  // started until open().
  VideoRecorder(const mjModel* m, int width, int height, double fps, bool thread, int sheet_thumb_width = 480);
  ~VideoRecorder();  // close() if open
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  // Starts ffmpeg writing path (sim::VideoWriter) and the video thread, which makes its renderer. False with
  // *error set when ffmpeg cannot start (the run goes on without video). Without a thread the renderer is
  // made here; a renderer that cannot be made throws std::runtime_error (as the camera's does).
  bool open(const std::string& path, std::string* error, const std::string& preset = sim::VideoWriter::kDefaultPreset);
  bool isOpen() const { return open_; }

  // Queues the frame (waits while every slot is busy). d: the state of the frame (mj_forward done), only read.
  void submit(const mjData* d, const VideoFrameInput& in);

  // Draws what is queued, stops the thread, finishes the file. True if every frame reached ffmpeg and it
  // exited with status 0.
  bool close();

  const std::string& error() const { return error_; }
  const std::string& logPath() const { return writer_.logPath(); }
  long framesWritten() const { return writer_.framesWritten(); }
  // The snapshots taken (complete after close()).
  const ContactSheet& sheet() const { return sheet_; }
  bool threaded() const { return thread_on_; }
  // The renderer's backend ("egl", "osmesa"; "-gpu" appended on a GPU) and GL_RENDERER, once open.
  const std::string& backend() const { return backend_; }
  const std::string& device() const { return device_; }
  // Wall time the physics thread waited for a free slot [s].
  double waitedS() const { return waited_s_; }
  // Draw + compose + write time of each frame [ms] (reserveTimings(n) first keeps submit() from allocating).
  const std::vector<double>& frameMs() const { return frame_ms_; }
  void reserveTimings(size_t frames) { frame_ms_.reserve(frames); }

 private:
  enum class SlotState { Free, Queued, Busy };
  struct Slot {
    std::unique_ptr<sim::ViewScene> scene;
    std::vector<uint8_t> inset_rgb;
    int inset_w = 0, inset_h = 0;
    vision::Detection det{};
    bool has_det = false;
    char caption[192] = "";
    char label[64] = "";
    bool snapshot = false;
    double t_s = 0;
    SlotState state = SlotState::Free;
  };
  void worker();
  void draw(sim::Renderer& r, Slot& s);  // the frame of s, into the file (and the sheet)
  void describe(const sim::Renderer& r);  // backend_, device_

  const mjModel* m_;
  int width_, height_;
  double fps_;
  bool thread_on_;
  bool open_ = false;
  sim::VideoWriter writer_;
  ContactSheet sheet_;
  std::vector<Slot> slots_;
  std::vector<uint8_t> frame_;             // the frame being composed (video thread)
  std::unique_ptr<sim::Renderer> own_renderer_;  // thread = false
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable work_cv_, free_cv_;
  int next_submit_ = 0;  // the slot the next frame goes to (slots are used in turn: the order is kept)
  bool stop_ = false, ready_ = false;
  std::string error_;
  std::string backend_ = "none", device_;
  double waited_s_ = 0;
  std::vector<double> frame_ms_;
};

}  // namespace sag::app
