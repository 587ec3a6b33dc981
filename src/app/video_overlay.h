// What the run's video shows besides the scene: an external view that keeps the robot, the object (and the
// people) in the picture, a caption (time, phase, node), force arrows, and a contact sheet of snapshots like
// the paper's sequence figures (contact_sheet.png), with the policy that picks the snapshot times.
//
// Camera model (MuJoCo's free camera, mjv_updateCamera): with azimuth a and elevation e, the camera looks
// along f = (cos e cos a, cos e sin a, sin e) from lookat - distance * f, up = (-sin e cos a, -sin e sin a,
// cos e); the vertical field of view is the model's <visual><global fovy> (Renderer::viewFovyDeg()), the
// horizontal one follows from the image's aspect ratio w / h (square pixels). World frame, SI units.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim/renderer.h"

namespace sag::app {

// ---------------------------------------------------------------------------------------------------------
// Framing the external view.

// A point the view must show, with the radius around it that must be inside the picture too [m].
struct FramePoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // [m] world; a non-finite point is ignored
  double margin_m = 0.3;
};

struct FramingOptions {
  double robot_margin_m = 1.0;    // [m] around the trunk: the legs, the arm stretched out
  double point_margin_m = 0.3;    // [m] around the object and every extra point (people, hands)
  double max_distance_m = 25.0;   // [m] never farther (a bottle thrown far away)
};

// The view that shows every point (a sphere of its margin around it) inside the vertical and horizontal
// field of view: lookat at the centre of the points' bounding box (the points, not their margins), the
// azimuth and elevation of base_view, and the distance the smallest that fits them, never closer than
// base_view.distance (which wins) nor farther than max_distance_m. fovy_deg: vertical field of view;
// aspect: width / height. Non-finite points are skipped; with none left, base_view is returned.
sim::FreeView framePoints(std::span<const FramePoint> points, const sim::FreeView& base_view, double fovy_deg,
                          double aspect, double max_distance_m = FramingOptions{}.max_distance_m);

// The robot (trunk position, margin robot_margin_m), the object and the extra points (people, hands; margin
// point_margin_m). At most kMaxFrameExtra extra points are used (no allocation).
inline constexpr int kMaxFrameExtra = 8;
sim::FreeView frameBoth(const Eigen::Vector3d& robot, const Eigen::Vector3d& object, const sim::FreeView& base_view,
                        double fovy_deg, double aspect, std::span<const Eigen::Vector3d> extra = {},
                        const FramingOptions& options = {});

// Smooths the framed view over time so that the video does not jump: lookat and distance follow the
// target through a first-order filter (time constant tau: 63 % of a step after tau, 95 % after 3 tau);
// azimuth and elevation are the target's. The first update (and the first after reset()) takes the target
// as is.
class ViewFramer {
 public:
  explicit ViewFramer(double time_constant_s = 1.0) : tau_(time_constant_s) {}
  const sim::FreeView& update(double t_s, const sim::FreeView& target);
  const sim::FreeView& view() const { return view_; }
  void reset() { started_ = false; }

 private:
  double tau_;
  bool started_ = false;
  double t_last_ = 0;
  sim::FreeView view_{};
};

// ---------------------------------------------------------------------------------------------------------
// Markers and text on the frame.

// Arrow length per newton of force [m/N]: 50 N draw a 1 m arrow.
inline constexpr double kForceArrowMetresPerNewton = 0.02;

// Adds the arrow of a force applied at a point of the robot: along the force, |f| * m_per_N long (capped at
// max_length_m, so beyond max_length_m / m_per_N newtons the length saturates), the tip at the point: it
// reads as the push arriving there. point and force in the world frame [m], [N]. Forces below 0.05 N draw
// nothing. Returns false if the markers are full.
bool addForceArrow(sim::ViewMarkers& markers, const Eigen::Vector3d& point_world, const Eigen::Vector3d& force_world_N,
                   double m_per_N = kForceArrowMetresPerNewton, double max_length_m = 3.0);

// Writes lines (top-left, one per line) in white on a dark translucent box into an RGB top-down image of
// w x h; the text size follows the image height (about 20 px per line at 720 px). Lines that do not fit
// are clipped; a null line is left blank. Throws std::invalid_argument if rgb is not w * h * 3 bytes.
void drawCaption(std::vector<uint8_t>& rgb, int w, int h, const char* const* lines, int n);

// ---------------------------------------------------------------------------------------------------------
// Snapshots.

// Thumbnails of video frames in a grid, each with its letter, time and label written on it, like the
// paper's sequence figures. The sheet is (cols * tw + (cols + 1) * kPad) x (rows * th + (rows + 1) * kPad)
// pixels, cols = min(columns, size()), rows = ceil(size() / cols), tw = thumb_width, th = the first frame's
// height scaled by tw / its width (later frames are resized to tw x th). White background.
class ContactSheet {
 public:
  static constexpr int kPad = 8;  // [px] between and around the thumbnails
  explicit ContactSheet(int thumb_width = 480);

  // rgb: top-down RGB of w x h (throws std::invalid_argument otherwise). The thumbnail is made here: the
  // frame buffer can be reused at once.
  void add(const std::vector<uint8_t>& rgb, int w, int h, double t_s, const std::string& label);
  // Writes the PNG (cv::imwrite). False with `error` set when empty or the file cannot be written.
  bool write(const std::string& png_path, int columns, std::string* error) const;

  int size() const { return static_cast<int>(thumbs_.size()); }
  void sheetSize(int columns, int* width, int* height) const;  // of write(), 0 x 0 when empty

 private:
  struct Thumb {
    std::vector<uint8_t> rgb;  // thumb_w_ x thumb_h_ x 3
    double t_s;
    std::string label;
  };
  int thumb_w_, thumb_h_ = 0;
  std::vector<Thumb> thumbs_;
};

// When to take the contact sheet's snapshots: at events (phase changes, a push, a throw's release, a catch,
// the grasp) and at evenly spaced fill-in times, at most max_total in all.
//  - Events: mark(t, label) when one happens; the snapshot is due at the next video frame. An event closer
//    than min_separation_s after the previous taken event (or while one is still pending) is dropped: the
//    earliest of a cluster is kept.
//  - Fill-ins: at k * duration_s / max_fill, k = 0 .. max_fill - 1 (the first at t = 0); one is skipped
//    when a snapshot was taken less than min_separation_s before it. At most max_fill of them, so at least
//    max_total - max_fill snapshots are left for events.
// due(t) is a few comparisons: call it at every video frame.
struct SnapshotPolicy {
  double duration_s = 10.0;  // [s] the run's planned duration (fill-in spacing)
  int max_total = 12;
  int max_fill = 6;
  double min_separation_s = 0.5;  // [s]
};

class SnapshotPicker {
 public:
  explicit SnapshotPicker(const SnapshotPolicy& policy);

  // An event at t_s (label copied, at most 63 characters kept). Returns whether it will be snapshot.
  bool mark(double t_s, const char* label);
  // Whether to take a snapshot at this video frame.
  bool due(double t_s) const;
  // The due snapshot's label: the event's, or fill_label for a fill-in (e.g. the current phase).
  const char* label(const char* fill_label = "") const { return pending_ ? pending_label_ : fill_label; }
  // The runner took the due snapshot at t_s.
  void taken(double t_s);

  int count() const { return count_; }
  int dropped() const { return dropped_; }  // events not snapshot (too close or over budget)

 private:
  SnapshotPolicy p_;
  double fill_period_;
  int next_fill_ = 0;       // index of the next fill-in time
  int count_ = 0, fills_ = 0, dropped_ = 0;
  bool pending_ = false;
  double last_event_t_ = -1e300;  // mark time of the last event taken or pending
  char pending_label_[64] = "";
};

}  // namespace sag::app
