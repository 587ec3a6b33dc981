#include "app/viewer.h"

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
#include "app/simulation.h"
#include "app/viewer_controls.h"
#include "robot/behavior/sag_motion.h"
#include "robot/model/robot_model.h"
#include "sim/camera_sensor.h"
#include "sim/depth_image.h"
#include "sim/faults.h"
#include "sim/world.h"
#include "robot/vision/segmentation.h"

namespace sag::app {

bool viewerAvailable() { return true; }

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// ---- keys ------------------------------------------------------------------------------------------------

struct KeyBinding {
  int key;
  ViewerAction action;
  const char* keys;  // for the help (one entry per action carries the text)
  const char* what;
};

// Right arrow: a single step while paused, a turn to the right otherwise (keyAction).
constexpr KeyBinding kKeys[] = {
    {GLFW_KEY_SPACE, ViewerAction::Pause, "Space", "pause / run"},
    {GLFW_KEY_PERIOD, ViewerAction::Step, "Right or .", "one 1 ms step, paused"},
    {GLFW_KEY_MINUS, ViewerAction::Slower, "- / =", "slower / faster (x0.5 / x2)"},
    {GLFW_KEY_KP_SUBTRACT, ViewerAction::Slower, nullptr, nullptr},
    {GLFW_KEY_EQUAL, ViewerAction::Faster, nullptr, nullptr},
    {GLFW_KEY_KP_ADD, ViewerAction::Faster, nullptr, nullptr},
    {GLFW_KEY_BACKSPACE, ViewerAction::Reset, "Backspace", "reset, as at start"},
    {GLFW_KEY_T, ViewerAction::ToggleTrot, "T", "trot start / stop"},
    {GLFW_KEY_UP, ViewerAction::Forward, "Up / Down, W / S", "forward +/- 0.1 m/s"},
    {GLFW_KEY_W, ViewerAction::Forward, nullptr, nullptr},
    {GLFW_KEY_DOWN, ViewerAction::Backward, nullptr, nullptr},
    {GLFW_KEY_S, ViewerAction::Backward, nullptr, nullptr},
    {GLFW_KEY_A, ViewerAction::Left, "A / D", "sideways +/- 0.1 m/s"},
    {GLFW_KEY_D, ViewerAction::Right, nullptr, nullptr},
    {GLFW_KEY_LEFT, ViewerAction::TurnLeft, "Left / Right, Q / E", "yaw rate +/- 0.1 rad/s"},
    {GLFW_KEY_Q, ViewerAction::TurnLeft, nullptr, nullptr},
    {GLFW_KEY_RIGHT, ViewerAction::TurnRight, nullptr, nullptr},
    {GLFW_KEY_E, ViewerAction::TurnRight, nullptr, nullptr},
    {GLFW_KEY_X, ViewerAction::ZeroVelocity, "X", "zero the velocities"},
    {GLFW_KEY_PAGE_UP, ViewerAction::HeightUp, "PageUp / PageDown, R / F", "height +/- 1 cm"},
    {GLFW_KEY_R, ViewerAction::HeightUp, nullptr, nullptr},
    {GLFW_KEY_PAGE_DOWN, ViewerAction::HeightDown, nullptr, nullptr},
    {GLFW_KEY_F, ViewerAction::HeightDown, nullptr, nullptr},
    {GLFW_KEY_END, ViewerAction::PitchDown, "End / Home", "pitch down / up 0.02 rad"},
    {GLFW_KEY_HOME, ViewerAction::PitchUp, nullptr, nullptr},
    {GLFW_KEY_G, ViewerAction::StartBehaviour, "G", "start the behaviour"},
    {GLFW_KEY_C, ViewerAction::ToggleInset, "C", "camera inset"},
    {GLFW_KEY_1, ViewerAction::ToggleContactForces, "1", "contact forces"},
    {GLFW_KEY_2, ViewerAction::ToggleGroundForces, "2", "trunk QP ground forces"},
    {GLFW_KEY_3, ViewerAction::ToggleSearchCircle, "3", "Search circle"},
    {GLFW_KEY_4, ViewerAction::ToggleArmReferences, "4", "wrist references"},
    {GLFW_KEY_H, ViewerAction::ToggleHelp, "H or F1", "this help"},
    {GLFW_KEY_F1, ViewerAction::ToggleHelp, nullptr, nullptr},
    {GLFW_KEY_ESCAPE, ViewerAction::Quit, "Esc", "quit"},
};

ViewerAction keyAction(int key, bool paused) {
  if (key == GLFW_KEY_RIGHT && paused) return ViewerAction::Step;
  for (const KeyBinding& b : kKeys) {
    if (b.key == key) return b.action;
  }
  return ViewerAction::None;
}

// The keys (mjr_overlay keeps a few hundred characters per column: short lines) and the mouse.
void helpText(std::string& keys, std::string& what) {
  for (const KeyBinding& b : kKeys) {
    if (!b.keys) continue;
    if (!keys.empty()) {
      keys += "\n";
      what += "\n";
    }
    keys += b.keys;
    what += b.what;
  }
}
constexpr const char* kMouseKeys = "Left drag\nRight drag\nScroll\nDouble-click\nRight double-click\nCtrl + Right drag";
constexpr const char* kMouseWhat = "rotate the view\nmove the view\nzoom\nselect a body\nlook at the point\npush the selected body";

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

// ---- drawing helpers: decorations appended to the scene's geoms (as MuJoCo's own decor) -------------------

bool addArrow(mjvScene& scn, const Eigen::Vector3d& from, const Eigen::Vector3d& to, const float rgba[4],
              double width_m) {
  if (scn.ngeom >= scn.maxgeom || !((to - from).squaredNorm() >= 1e-6) || !from.allFinite() || !to.allFinite()) {
    return false;
  }
  mjvGeom& g = scn.geoms[scn.ngeom];
  const mjtNum zero[3] = {0, 0, 0}, eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(&g, mjGEOM_ARROW, zero, zero, eye, rgba);
  mjv_makeConnector(&g, mjGEOM_ARROW, width_m, from.x(), from.y(), from.z(), to.x(), to.y(), to.z());
  g.size[2] *= 2.0f;  // MuJoCo 2.2 draws an arrow over half its size[2] (see sim/renderer.cpp, addMarkers)
  g.emission = 0.3f;
  ++scn.ngeom;
  return true;
}

bool addSphere(mjvScene& scn, const Eigen::Vector3d& p, double radius_m, const float rgba[4]) {
  if (scn.ngeom >= scn.maxgeom || !p.allFinite()) return false;
  mjvGeom& g = scn.geoms[scn.ngeom];
  const mjtNum size[3] = {radius_m, radius_m, radius_m}, pos[3] = {p.x(), p.y(), p.z()};
  const mjtNum eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(&g, mjGEOM_SPHERE, size, pos, eye, rgba);
  g.emission = 0.3f;
  ++scn.ngeom;
  return true;
}

void addSegment(mjvScene& scn, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const float rgba[4],
                double radius_m) {
  if (scn.ngeom >= scn.maxgeom) return;
  mjvGeom& g = scn.geoms[scn.ngeom];
  const mjtNum zero[3] = {0, 0, 0}, eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(&g, mjGEOM_CAPSULE, zero, zero, eye, rgba);
  mjv_makeConnector(&g, mjGEOM_CAPSULE, radius_m, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
  g.emission = 0.3f;
  ++scn.ngeom;
}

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

// Under LeakSanitizer (the sanitized build, scripts/sanitize.sh): glfwTerminate unloads the GLX driver, and the
// few allocations the driver keeps from MuJoCo's texture upload are then reported from an unnamed module, which
// scripts/asan.supp cannot match (seen in ViewerXvfb). Every loaded library is marked never to be unloaded, so
// the leak report names it. A normal build does nothing here.
void keepLibrariesLoadedForTheLeakCheck() {
#if defined(__SANITIZE_ADDRESS__)
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        auto* v = static_cast<std::vector<std::string>*>(out);
        if (info->dlpi_name && info->dlpi_name[0]) v->push_back(info->dlpi_name);
        return 0;
      },
      &names);
  // Outside dl_iterate_phdr, which holds the loader's lock.
  for (const std::string& n : names) dlopen(n.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE);
#endif
}

Viewer::~Viewer() {
  keepLibrariesLoadedForTheLeakCheck();
  freeGl();
  if (win_) glfwDestroyWindow(win_);
  if (glfw_) glfwTerminate();
}

std::string g_glfw_error;
void glfwError(int code, const char* what) {
  g_glfw_error = what ? what : "";
  (void)code;
}

void Viewer::openWindow() {
  glfwSetErrorCallback(glfwError);
  const char* display = std::getenv("DISPLAY");
  const std::string how =
      ". The viewer needs an X display; on a machine without one, run it under Xvfb: "
      "xvfb-run -s \"-screen 0 1280x800x24\" sag view " + s_.name;
  if (!display || !display[0]) throw InputError("sag view: no display ($DISPLAY is not set)" + how);
  if (!glfwInit()) {
    throw InputError("sag view: cannot open the display '" + std::string(display) + "' (glfwInit: " +
                     g_glfw_error + ")" + how);
  }
  glfw_ = true;
  glfwWindowHint(GLFW_SAMPLES, 0);  // no MSAA: Mesa's llvmpipe renders on the CPU
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  win_ = glfwCreateWindow(o_.width, o_.height, ("sag view " + s_.name).c_str(), nullptr, nullptr);
  if (!win_) {
    throw InputError("sag view: cannot create an OpenGL window on '" + std::string(display) + "' (" + g_glfw_error +
                     ")" + how);
  }
  glfwMakeContextCurrent(win_);
  // MuJoCo 2.2 binds GL once, through the first of eglGetProcAddress / OSMesaGetProcAddress /
  // glXGetProcAddressARB visible in the process (sim/renderer.cpp): make the libGL that GLFW opened (locally)
  // visible, so that it binds to this window's GLX context.
  dlopen("libGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
  glfwSwapInterval(0);  // the loop paces itself
  glfwSetWindowUserPointer(win_, this);
  glfwSetKeyCallback(win_, onKey);
  glfwSetMouseButtonCallback(win_, onButton);
  glfwSetCursorPosCallback(win_, onMove);
  glfwSetScrollCallback(win_, onScroll);
}

void Viewer::makeGl() {
  const mjModel* m = ss_->world().model();
  const SimSetup& sim = s_.sim;
  if (sim.camera_enabled && (sim.camera_width > m->vis.global.offwidth || sim.camera_height > m->vis.global.offheight)) {
    throw InputError(s_.sim.scene_path + ": the camera's " + std::to_string(sim.camera_width) + "x" +
                     std::to_string(sim.camera_height) + " exceeds the offscreen buffer (<visual><global offwidth/offheight>)");
  }
  mjv_defaultScene(&scn_);
  mjr_defaultContext(&con_);
  mjv_makeScene(m, &scn_, std::max(2000, 2 * m->ngeom + 300));
  // The camera's scene as sim::Renderer draws it for sag run (no skybox, shadows, reflections or sites; the
  // floor's texture per camera.textures).
  cam_scene_ = std::make_unique<sim::CameraScene>(m, sim.camera_textures);
  cam_id_ = mj_name2id(m, mjOBJ_CAMERA, kCameraName);
  mjr_makeContext(m, &con_, mjFONTSCALE_100);
  gl_made_ = true;
  // Shadows and reflections cost extra passes on a CPU rasteriser.
  scn_.flags[mjRND_SHADOW] = 0;
  scn_.flags[mjRND_REFLECTION] = 0;
  const size_t n = static_cast<size_t>(sim.camera_width) * sim.camera_height;
  cam_rgb_bottom_up_.assign(3 * n, 0);
  cam_depth_raw_.assign(n, 1.0f);
}

void Viewer::freeGl() {
  if (!gl_made_) return;
  mjr_freeContext(&con_);
  mjv_freeScene(&scn_);
  cam_scene_.reset();
  gl_made_ = false;
}

void Viewer::rebuild() {
  freeGl();
  ss_.reset();
  c_.teleop = initialTeleop(s_.robot.behaviour.script.command);
  ss_ = std::make_unique<Session>(s_, &c_.teleop, [this](sim::RgbdFrame& out) { renderCamera(out); });
  makeGl();
  mjv_defaultPerturb(&pert_);
  rtf_sim0_ = ss_->world().time();
  rtf_wall0_ = Clock::now();
}

// One tick: the viewer's push on the selected body, then the Simulation's step (app/simulation.h), as `sag run`.
bool Viewer::tick() {
  Session& ss = *ss_;
  if (ss.stopped) return false;
  sim::World& world = ss.world();
  world.setPerturbation(pert_);
  const double f = world.perturbationForce().norm();
  push_max_n_ = std::max(push_max_n_, f);
  push_impulse_ns_ += f * world.timestep();
  const StepStatus status = ss.sim.step();
  const TickRecord& rec = ss.rec();
  EventQueue& events = ss.sim.robot().events();
  if (events.size() > 0) {  // the last one, for the overlay (the runner writes them to events.jsonl)
    const Event& e = events[events.size() - 1];
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%.2f s %s %s%s%s", e.t_s, e.what, e.node[0] ? e.node : e.detail,
                  e.node[0] ? " -> " : "", e.node[0] ? e.to : "");
    ss.last_event = buf;
  }
  events.clear();
  const Eigen::Vector3d& p = rec.state.base_pos;
  if (ss.last_base.allFinite()) ss.max_tick_step_m = std::max(ss.max_tick_step_m, (p - ss.last_base).norm());
  ss.last_base = p;
  if (status == StepStatus::Fell) {
    ss.stopped = true;
    ss.stop_reason = std::string("FELL: ") + ss.sim.fallReason();
    return false;
  }
  if (status == StepStatus::MujocoReset) {
    ss.stopped = true;
    ss.stop_reason = "MuJoCo reset the state (" + world.warnings().text + ")";
    return false;
  }
  return true;
}

// The eye-in-hand camera in the window's context: the offscreen buffer, the model camera, RGB + depth read
// back, then the window buffer again.
void Viewer::renderCamera(sim::RgbdFrame& out) {
  Session& ss = *ss_;
  const mjModel* m = ss.world().model();
  const int w = s_.sim.camera_width, h = s_.sim.camera_height;
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  cam_scene_->update(ss.world().data(), cam_id_);
  const mjrRect vp{0, 0, w, h};
  mjr_render(vp, &cam_scene_->mjv(), &con_);
  mjr_readPixels(cam_rgb_bottom_up_.data(), cam_depth_raw_.data(), vp, &con_);
  mjr_setBuffer(mjFB_WINDOW, &con_);
  const size_t n = static_cast<size_t>(w) * h;
  if (out.width != w || out.height != h) {
    out.width = w;
    out.height = h;
    out.rgb.resize(3 * n);
    out.depth_m.resize(n);
  }
  sim::flipRows(cam_rgb_bottom_up_.data(), w, h, out.rgb.data());
  sim::depthFromBuffer(m, cam_depth_raw_.data(), w, h, out.depth_m.data());
}

void Viewer::addDecorations() {
  const Session& ss = *ss_;
  const RobotModel& model = ss.sim.robot().model();  // the robot's own estimate of where it is
  const TickRecord& rec = ss.rec();
  auto world_of = [&](const Eigen::Vector3d& p_hf) -> Eigen::Vector3d {
    return model.basePosition() + model.horizontalRotation() * p_hf;
  };
  if (c_.ground_forces) {  // the trunk QP's forces ON the robot, at the feet: 1 m per 2 kN
    static const float kGrf[4] = {0.1f, 0.8f, 0.2f, 1};
    if (const locomotion::LocomotionController* loco = ss.sim.robot().wbc().locomotion()) {
      const locomotion::GroundForces& gf = loco->telemetry().forces;
      for (int l = 0; l < kNumLegs; ++l) {
        const Eigen::Vector3d p = model.footPosition(l);
        addArrow(scn_, p, p + 5e-4 * gf.F[l], kGrf, 0.015);
      }
    }
  }
  if (c_.search_circle) {  // the wrist's Search circle (sag.search.*), its front arc, and the limits A and B
    static const float kArc[4] = {0.2f, 0.6f, 1.0f, 0.9f}, kLim[4] = {1.0f, 0.4f, 0.1f, 1};
    const behavior::SearchParams& sp = s_.robot.behaviour.tree.sag.search;
    const int n = 48;
    const double a = -sp.limit_b_rad, b = sp.limit_a_rad;
    Eigen::Vector3d prev = world_of(behavior::searchWristPoint(sp, a));
    for (int i = 1; i <= n; ++i) {
      const Eigen::Vector3d p = world_of(behavior::searchWristPoint(sp, a + (b - a) * i / n));
      addSegment(scn_, prev, p, kArc, 0.006);
      prev = p;
    }
    addSphere(scn_, world_of(behavior::searchLimitA(sp)), 0.025, kLim);
    addSphere(scn_, world_of(behavior::searchLimitB(sp)), 0.025, kLim);
  }
  if (c_.arm_references) {  // what the arm follows: the Shelbow's wrist point (eq. 6), the TCP (eq. 7)
    static const float kWrist[4] = {1.0f, 0.9f, 0.1f, 1}, kTcp[4] = {1.0f, 0.2f, 0.9f, 1};
    addSphere(scn_, world_of(rec.wbc.arm_ref.wrist_pos_hf), 0.03, kWrist);
    if (rec.wbc.arm_ref.wrist_mode == arm::WristMode::Cartesian) {
      addSphere(scn_, world_of(rec.wbc.arm_ref.ee_pos_hf), 0.02, kTcp);
    }
  }
  const Eigen::Vector3d f = ss.world().perturbationForce();
  if (pert_.active && pert_.select > 0 && f.norm() > 1e-3) {  // the push, at the body's COM: 1 m per 1 kN
    static const float kPush[4] = {1.0f, 0.15f, 0.1f, 1};
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(ss.world().data()->xipos + 3 * pert_.select);
    addArrow(scn_, p - 1e-3 * f, p, kPush, 0.02);
  }
}

void Viewer::drawInset(const mjrRect& vp) {
  const sim::RgbdFrame& cam = ss_->frames.image;
  if (cam.rgb.empty()) return;
  // As the runner's video inset: the camera image with the detection the robot made.
  inset_top_down_ = cam.rgb;
  const vision::PerceptionOut& p = ss_->rec().perception;
  if (p.everSeen() && p.det.valid) vision::drawDetection(inset_top_down_.data(), cam.width, cam.height, p.det);
  const int ih = std::min(cam.height, vp.height / 3), iw = ih * cam.width / cam.height;
  if (iw <= 0 || ih <= 0) return;
  const cv::Mat src(cam.height, cam.width, CV_8UC3, inset_top_down_.data());
  cv::resize(src, inset_scaled_, cv::Size(iw, ih), 0, 0, cv::INTER_AREA);
  inset_bottom_up_.resize(3 * static_cast<size_t>(iw) * ih);
  sim::flipRows(inset_scaled_.data, iw, ih, inset_bottom_up_.data());
  const mjrRect frame{vp.width - iw - 10, vp.height - ih - 10, iw + 4, ih + 4};
  mjr_rectangle(frame, 1, 1, 1, 1);
  const mjrRect rect{vp.width - iw - 8, vp.height - ih - 8, iw, ih};
  mjr_drawPixels(inset_bottom_up_.data(), nullptr, rect, &con_);
}

void Viewer::drawOverlay(const mjrRect& vp) {
  const Session& ss = *ss_;
  const TickRecord& rec = ss.rec();
  const control::Supervisor& sup = ss.sim.robot().wbc().supervisor();
  const bool teleop = c_.teleop.active;
  const locomotion::BaseCommand& cmd = rec.references.base;
  char keys[512], vals[1024];
  std::snprintf(keys, sizeof(keys),
                "Time\nReal-time factor\nSlow motion\nPhase\nBase command\nTrot\nSupervisor\nBase\nPush\n%s%s",
                ss.last_event.empty() ? "" : "Last event\n", ss.stopped ? "STOPPED\n" : "");
  const Eigen::Vector3d f = ss.world().perturbationForce();
  char push[96] = "none (select: double-click, then Ctrl + right drag)";
  if (f.norm() > 0) std::snprintf(push, sizeof(push), "%.0f N on %s", f.norm(), mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select));
  else if (pert_.select > 0) std::snprintf(push, sizeof(push), "%s selected (Ctrl + right drag)", mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select));
  std::snprintf(vals, sizeof(vals),
                "%.2f s%s\n%.2fx%s\nx%.3g\n%s%s\nvx %+.2f  vy %+.2f m/s  yaw %+.2f rad/s  h %.2f m  pitch %+.2f rad\n"
                "%s\n%s%s\nx %.2f  y %.2f  z %.2f m\n%s\n%s%s%s",
                rec.t_s, c_.paused ? "  (paused)" : "", rtf_, rtf_ < 0.9 * c_.speed && !c_.paused ? "  (cannot keep up)" : "",
                c_.speed, rec.phase[0] ? rec.phase : "-", teleop ? "  (G: start the behaviour)" : "", cmd.vx, cmd.vy,
                cmd.yaw_rate, cmd.height, cmd.pitch, rec.wbc.trotting ? "on" : (rec.references.trot ? "starting" : "off"),
                sup.tripped() ? "DAMPING: " : "ok", sup.tripped() ? std::string(control::toString(sup.reason())).c_str() : "",
                rec.state.base_pos.x(), rec.state.base_pos.y(), rec.state.base_pos.z(), push,
                ss.last_event.c_str(), ss.last_event.empty() ? "" : "\n", ss.stopped ? (ss.stop_reason + " (Backspace: reset)").c_str() : "");
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, keys, vals, &con_);
  if (c_.help) {
    std::string hk, hw;
    helpText(hk, hw);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMRIGHT, vp, hk.c_str(), hw.c_str(), &con_);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, kMouseKeys, kMouseWhat, &con_);
  } else {
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, "H or F1", "help", &con_);
  }
}

void Viewer::render() {
  const Session& ss = *ss_;
  int w = 0, h = 0;
  glfwGetFramebufferSize(win_, &w, &h);
  const mjrRect vp{0, 0, w, h};
  mjr_setBuffer(mjFB_WINDOW, &con_);
  opt_.flags[mjVIS_CONTACTFORCE] = c_.contact_forces;
  opt_.flags[mjVIS_PERTFORCE] = 1;
  mjv_updateScene(ss.world().model(), const_cast<mjData*>(ss.world().data()), &opt_, &pert_, &cam_, mjCAT_ALL, &scn_);
  addDecorations();
  mjr_render(vp, &scn_, &con_);
  if (c_.inset && s_.sim.camera_enabled) drawInset(vp);
  drawOverlay(vp);
  glfwSwapBuffers(win_);
  ++frames_drawn_;
}

void Viewer::writeState(double wall_s) {
  const Session& ss = *ss_;
  const TickRecord& rec = ss.rec();
  const control::Supervisor& sup = ss.sim.robot().wbc().supervisor();
  const locomotion::BaseCommand& cmd = rec.references.base;
  const Eigen::Vector3d f = ss.world().perturbationForce();
  const Eigen::Vector3d& p = rec.state.base_pos;
  nlohmann::ordered_json j;
  j["t_s"] = rec.t_s;
  j["wall_s"] = wall_s;
  j["real_time_factor"] = rtf_;
  j["speed"] = c_.speed;
  j["paused"] = c_.paused;
  j["phase"] = rec.phase;
  j["teleop"] = c_.teleop.active;
  j["trot"] = rec.wbc.trotting;
  j["base_pos"] = {p.x(), p.y(), p.z()};
  j["base_cmd"] = {{"vx", cmd.vx}, {"vy", cmd.vy}, {"yaw_rate", cmd.yaw_rate}, {"height", cmd.height}, {"pitch", cmd.pitch}};
  j["supervisor"] = sup.tripped() ? "damping" : "ok";
  j["supervisor_reason"] = std::string(control::toString(sup.reason()));
  j["selected_body"] = pert_.select > 0 ? mj_id2name(ss.world().model(), mjOBJ_BODY, pert_.select) : "";
  j["push_active"] = pert_.active != 0;
  j["push_force_n"] = {f.x(), f.y(), f.z()};
  j["push_max_n"] = push_max_n_;  // since the last report
  j["push_impulse_ns"] = push_impulse_ns_;
  j["max_tick_step_m"] = ss.max_tick_step_m;
  j["stopped"] = ss.stopped ? ss.stop_reason : "";
  j["resets"] = resets_;
  j["frames_drawn"] = frames_drawn_;
  j["camera_frames"] = ss.frames.sensor.captured();
  j["detection"] = rec.perception.det.valid;
  push_max_n_ = 0;
  // Whole or not at all: a reader never sees half of it.
  const std::string tmp = o_.state_file + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump() << "\n";
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o_.state_file, ec);
}

// ---- input (as MuJoCo's simulate) -------------------------------------------------------------------------

void Viewer::onKey(GLFWwindow* w, int key, int, int act, int) {
  Viewer& v = *of(w);
  if (act == GLFW_RELEASE) return;
  const ViewerAction a = keyAction(key, v.c_.paused);
  if (act == GLFW_REPEAT && a != ViewerAction::Step) return;  // a held key is one press (a step repeats)
  applyAction(a, v.c_, v.s_.robot.wbc.locomotion.limits);
}

void Viewer::select(bool left, bool ctrl) {
  int w = 0, h = 0;
  glfwGetWindowSize(win_, &w, &h);
  if (w <= 0 || h <= 0) return;
  mjtNum selpnt[3];
  int geom = -1, skin = -1;
  const mjModel* m = ss_->world().model();
  const mjData* d = ss_->world().data();
  const int body = mjv_select(m, d, &opt_, static_cast<mjtNum>(w) / h, lastx_ / w, (h - lasty_) / h, &scn_, selpnt,
                              &geom, &skin);
  if (left) {  // select a body (the world, or nothing: none)
    if (body > 0) {
      pert_.select = body;
      pert_.skinselect = skin;
      // The clicked point in the body frame, as simulate keeps it (MuJoCo 2.2's mjv_applyPerturbForce pulls
      // the body's COM, xipos, towards refpos, which mjv_initPerturb starts at the COM: the push acts there).
      mjtNum tmp[3];
      mju_sub3(tmp, selpnt, d->xpos + 3 * body);
      mju_mulMatTVec(pert_.localpos, d->xmat + 9 * body, tmp, 3, 3);
    } else {
      pert_.select = 0;
      pert_.skinselect = -1;
    }
    pert_.active = 0;
  } else if (body >= 0) {  // right: look at the point (Ctrl: follow the body)
    if (ctrl && body > 0) {
      cam_.type = mjCAMERA_TRACKING;
      cam_.trackbodyid = body;
    } else {
      cam_.type = mjCAMERA_FREE;
      for (int i = 0; i < 3; ++i) cam_.lookat[i] = selpnt[i];
    }
  }
}

void Viewer::onButton(GLFWwindow* w, int button, int act, int mods) {
  Viewer& v = *of(w);
  v.left_ = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  v.right_ = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  v.middle_ = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &v.lastx_, &v.lasty_);
  const bool ctrl = (mods & GLFW_MOD_CONTROL) != 0;
  // The push: Ctrl + right drag translates (a spring force towards the dragged point), Ctrl + left drag rotates
  // (a torque); the selected body's pose is never written.
  int pert = 0;
  if (ctrl && v.pert_.select > 0) {
    if (v.right_) pert = mjPERT_TRANSLATE;
    else if (v.left_) pert = mjPERT_ROTATE;
  }
  if (pert && !v.pert_.active) mjv_initPerturb(v.ss_->world().model(), v.ss_->world().data(), &v.scn_, &v.pert_);
  v.pert_.active = pert;
  if (act == GLFW_PRESS && (button == GLFW_MOUSE_BUTTON_LEFT || button == GLFW_MOUSE_BUTTON_RIGHT)) {
    const double now = glfwGetTime();
    // Two presses within 0.3 s, or, when the frames are slower than that (GLFW hands over events only when
    // polled and has no event times), in the same or the next poll.
    if (button == v.last_button_ && (now - v.last_click_ < 0.3 || v.polls_ - v.last_click_poll_ <= 1)) {
      v.select(button == GLFW_MOUSE_BUTTON_LEFT, ctrl);
      v.last_click_ = -1;
      v.last_click_poll_ = -10;
    } else {
      v.last_click_ = now;
      v.last_click_poll_ = v.polls_;
    }
    v.last_button_ = button;
  }
}

void Viewer::onMove(GLFWwindow* w, double x, double y) {
  Viewer& v = *of(w);
  const double dx = x - v.lastx_, dy = y - v.lasty_;
  v.lastx_ = x;
  v.lasty_ = y;
  if (!v.left_ && !v.right_ && !v.middle_) return;
  int width = 0, height = 0;
  glfwGetWindowSize(w, &width, &height);
  if (height <= 0) return;
  const bool shift = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  const int action = v.right_ ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V)
                     : v.left_ ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V)
                               : mjMOUSE_ZOOM;
  if (v.pert_.active) {
    mjv_movePerturb(v.ss_->world().model(), v.ss_->world().data(), action, dx / height, dy / height, &v.scn_, &v.pert_);
  } else {
    mjv_moveCamera(v.ss_->world().model(), action, dx / height, dy / height, &v.scn_, &v.cam_);
  }
}

void Viewer::onScroll(GLFWwindow* w, double, double dy) {
  Viewer& v = *of(w);
  mjv_moveCamera(v.ss_->world().model(), mjMOUSE_ZOOM, 0, -0.05 * dy, &v.scn_, &v.cam_);
}

// ---- the loop ---------------------------------------------------------------------------------------------

int Viewer::run() {
  openWindow();
  rebuild();
  c_.speed = std::clamp(o_.speed, ViewerControls::kMinSpeed, ViewerControls::kMaxSpeed);
  mjv_defaultOption(&opt_);
  mjv_defaultCamera(&cam_);
  // The scenario's view, following the robot (Ctrl + right double-click follows another body, right
  // double-click looks at a point).
  cam_.type = mjCAMERA_TRACKING;
  cam_.trackbodyid = ss_->world().bodyId(kBaseBody);
  cam_.distance = s_.outputs.view_distance_m;
  cam_.azimuth = s_.outputs.view_azimuth_deg;
  cam_.elevation = s_.outputs.view_elevation_deg;

  const double frame_period = 1.0 / std::clamp(o_.fps, 1.0, 240.0);
  const auto start = Clock::now();
  auto last_loop = start, last_state = start - std::chrono::seconds(1);
  double sim_target = ss_->world().time();
  while (!glfwWindowShouldClose(win_) && !c_.quit && stopSignal() == 0) {
    const auto loop_start = Clock::now();
    glfwPollEvents();
    ++polls_;
    if (c_.reset) {
      c_.reset = false;
      ++resets_;
      rebuild();
      sim_target = ss_->world().time();
    }
    // Real time, or slow motion: the simulation may use the frame's time; what it cannot do in it is dropped
    // (never caught up later), so the achieved factor drops below the wanted one.
    const double wall_dt = std::min(0.25, std::chrono::duration<double>(loop_start - last_loop).count());
    last_loop = loop_start;
    if (!c_.paused) {
      sim_target += wall_dt * c_.speed;
      while (ss_->world().time() < sim_target && secondsSince(loop_start) < frame_period) {
        if (!tick()) break;
      }
      if (ss_->stopped) c_.paused = true;
      sim_target = std::min(sim_target, ss_->world().time() + frame_period * c_.speed);
    } else {
      for (; c_.steps > 0; --c_.steps) tick();
      sim_target = ss_->world().time();
    }
    const double rtf_wall = std::chrono::duration<double>(loop_start - rtf_wall0_).count();
    if (rtf_wall >= 1.0) {
      rtf_ = (ss_->world().time() - rtf_sim0_) / rtf_wall;
      rtf_sim0_ = ss_->world().time();
      rtf_wall0_ = loop_start;
    }
    render();
    if (!o_.state_file.empty() && secondsSince(last_state) >= 1.0) {
      last_state = Clock::now();
      writeState(secondsSince(start));
    }
    const double left = frame_period - secondsSince(loop_start);
    if (left > 0) {
      glfwWaitEventsTimeout(left);
      ++polls_;
    }
  }
  if (!o_.state_file.empty()) writeState(secondsSince(start));
  return 0;
}

}  // namespace

int runViewer(const Scenario& s, const ViewerOptions& o) {
  cv::setNumThreads(1);  // as the runner: one OpenCV thread for the segmentation
  Viewer v(s, o);
  return v.run();
}

}  // namespace sag::app
