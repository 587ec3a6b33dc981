// The viewer's window (`sag view`, app/viewer.h) as a class, shared by its two files: viewer.cpp (the window,
// the keys and the mouse, the loop) and viewer_draw.cpp (the scene, the decorations, the camera inset, the
// overlay, the state file). Internal to src/app/ and built only with GLFW.
#pragma once

#include <GLFW/glfw3.h>
#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "app/interrupt.h"
#include "app/viewer.h"
#include "app/simulation.h"
#include "app/viewer_controls.h"
#include "robot/behavior/sag_motion.h"
#include "robot/model/robot_model.h"
#include "sim/camera_sensor.h"
#include "sim/depth_image.h"
#include "sim/faults.h"
#include "sim/world.h"
#include "robot/vision/segmentation.h"

namespace sag::app::viewer_detail {

using Clock = std::chrono::steady_clock;
inline double secondsSince(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// The keys' help (mjr_overlay keeps a few hundred characters per column: short lines) and the mouse's.
void helpText(std::string& keys, std::string& what);
inline constexpr const char* kMouseKeys = "Left drag\nRight drag\nScroll\nDouble-click\nRight double-click\nCtrl + Right drag";
inline constexpr const char* kMouseWhat = "rotate the view\nmove the view\nzoom\nselect a body\nlook at the point\npush the selected body";

// ---- one build of the scenario: what Backspace rebuilds --------------------------------------------------

// The viewer's camera: rendered in the window's GL context (Viewer::renderCamera) at the sensor's rate.
struct ViewerFrames : sim::FrameSource {
  explicit ViewerFrames(const sim::CameraSensorParams& p) : sensor(p) {}
  bool due(double t) const override { return sensor.due(t); }
  void capture(const mjData*, double t) override {
    render(image);
    sensor.capture(image, t);
  }
  const sim::CameraFrame* deliver(double t) override { return sensor.deliver(t); }
  sim::CameraSensor sensor;
  std::function<void(sim::RgbdFrame&)> render;
  sim::RgbdFrame image;  // the last rendered camera image (top-down)
};

struct Session {
  Simulation sim;
  ViewerFrames frames;
  bool stopped = false;      // a fall or a MuJoCo reset: the physics waits for a reset
  std::string stop_reason;
  std::string last_event;
  double max_tick_step_m = 0;  // the largest base displacement in one tick so far (a teleport would show)
  Eigen::Vector3d last_base = Eigen::Vector3d::Constant(NAN);

  Session(const Scenario& s, const behavior::Teleop* teleop, std::function<void(sim::RgbdFrame&)> render)
      : sim(s), frames(s.sim.camera_sensor) {
    sim.robot().setTeleop(teleop);
    frames.render = std::move(render);
    if (s.sim.camera_enabled) sim.setFrameSource(&frames);
    last_base = sim.world().measure().state.base_pos;
  }
  sim::World& world() { return sim.world(); }
  const sim::World& world() const { return sim.world(); }
  const TickRecord& rec() const { return sim.record(); }
};

// ---- the viewer -----------------------------------------------------------------------------------------

class Viewer {
 public:
  Viewer(const Scenario& s, const ViewerOptions& o) : s_(s), o_(o) {}
  ~Viewer();
  int run();

 private:
  void openWindow();
  void makeGl();   // scenes and the MuJoCo GL context, for the session's model
  void freeGl();
  void rebuild();  // Backspace: a new session, as at start
  bool tick();     // one Simulation step, as `sag run`; false when the physics stopped
  void renderCamera(sim::RgbdFrame& out);
  void render();
  void addDecorations();
  void drawInset(const mjrRect& vp);
  void drawOverlay(const mjrRect& vp);
  void writeState(double wall_s);

  // GLFW callbacks (the viewer is the window's user pointer).
  static Viewer* of(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }
  static void onKey(GLFWwindow* w, int key, int scancode, int act, int mods);
  static void onButton(GLFWwindow* w, int button, int act, int mods);
  static void onMove(GLFWwindow* w, double x, double y);
  static void onScroll(GLFWwindow* w, double dx, double dy);
  void select(bool left, bool ctrl);

  const Scenario& s_;
  ViewerOptions o_;
  ViewerControls c_;
  std::unique_ptr<Session> ss_;
  GLFWwindow* win_ = nullptr;
  bool glfw_ = false;
  mjvScene scn_{};
  sim::ViewMarkers markers_;  // the decorations of the frame being drawn
  std::unique_ptr<sim::CameraScene> cam_scene_;  // what the robot's camera sees (as sag run draws it)
  int cam_id_ = -1;
  mjrContext con_{};
  mjvOption opt_{};
  mjvCamera cam_{};
  mjvPerturb pert_{};
  bool gl_made_ = false;
  // Mouse (as MuJoCo's simulate).
  bool left_ = false, right_ = false, middle_ = false;
  double lastx_ = 0, lasty_ = 0, last_click_ = -1;
  int last_button_ = -1;
  long polls_ = 0, last_click_poll_ = -10;  // event polls so far; the one that saw the last press
  // Pacing and what the overlay shows.
  double rtf_ = 0;  // achieved real-time factor over the last second
  double rtf_sim0_ = 0;
  Clock::time_point rtf_wall0_;
  int resets_ = 0;
  long frames_drawn_ = 0;
  double push_max_n_ = 0;       // the largest push force since the last state report [N]
  double push_impulse_ns_ = 0;  // the push's impulse since start (|F| dt summed) [N s]
  // The inset: the camera image with the detection, scaled, bottom-up for mjr_drawPixels.
  std::vector<uint8_t> inset_top_down_, inset_bottom_up_, cam_rgb_bottom_up_;
  std::vector<float> cam_depth_raw_;
  cv::Mat inset_scaled_;
};

}  // namespace sag::app::viewer_detail
