// RunVideo: the run's video observer. At each video instant it frames the robot, the object and the people,
// draws the force a person applies as an arrow, a caption (time, phase) and the camera inset with the robot's
// detection, picks the contact sheet's snapshots at the run's events, and hands the frame to the VideoRecorder
// (app/video_recorder.h, its own thread).
#pragma once

#include <memory>
#include <string>

#include "app/scenario.h"
#include "app/tick_record.h"
#include "app/video_overlay.h"
#include "app/video_recorder.h"

namespace sag::app {

// The external view that frames the robot, the object and the people (standing point and hand of each).
sim::FreeView framedView(const Scenario& s, double fovy_deg, const Eigen::Vector3d& base,
                         const Eigen::Vector3d& object, const PeopleRecord& pr);

class RunVideo {
 public:
  // Opens path (video.mp4); open() false: no video (error() says why), the run goes on.
  RunVideo(const Scenario& s, const mjModel* m, const std::string& path);
  bool open() const { return rec_ != nullptr; }
  const std::string& error() const { return error_; }
  // A moment for the contact sheet (a person's event).
  void mark(double t, const char* label) { picker_.mark(t, label); }
  // After each tick: the world's data at the tick, the camera image the robot got last (nullptr: none).
  void onTick(const TickRecord& rec, const mjData* d, const sim::RgbdFrame* inset);
  // Ends the video; true when it was written whole. Writes the contact sheet next to it.
  bool close(const std::string& sheet_path, bool* sheet_written);
  const VideoRecorder* recorder() const { return rec_.get(); }

 private:
  const Scenario& s_;
  std::unique_ptr<VideoRecorder> rec_;
  std::string error_;
  double fovy_deg_ = 45, period_ = 1.0 / 30, next_ = 0;
  ViewFramer framer_{1.0};
  SnapshotPicker picker_;
  sim::ViewMarkers markers_;
  const char* last_phase_ = "";
};

}  // namespace sag::app
