// Headless offscreen MuJoCo rendering on the CPU (Mesa llvmpipe/softpipe): RGB + metric depth from a model
// camera, and an RGB "free" view for videos.
//
// OpenGL context selection: EGL surfaceless first (no X server, no pbuffer), OSMesa as fallback.
// Environment variable SAG_GL forces one backend:
//   SAG_GL=egl     only try EGL (surfaceless Mesa platform, desktop GL API);
//   SAG_GL=osmesa  only try OSMesa;
//   unset/empty    EGL, then OSMesa.
// MuJoCo 2.2 binds the GL entry points once per process, so the first backend that works is kept for every
// later Renderer of the process (SAG_GL asking for the other one then throws).
// The context is made current on the constructing thread; renderCamera()/renderView() re-make it current
// if another Renderer's context took over. Use each Renderer from the thread that created it.
// libEGL / libOSMesa are dlopen()ed at run time (see renderer.cpp for why); they must not be linked into
// the program with --no-as-needed, or the OSMesa fallback cannot work.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "robot/vision/camera_model.h"

namespace sag::sim {

// Pinhole intrinsics (OpenCV convention, square pixels): the camera model of vision/.
using CameraIntrinsics = vision::CameraIntrinsics;

// One RGB-D image. Rows are stored top-down (row 0 is the top of the image).
struct RgbdFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;    // 3 bytes/pixel, R G B
  std::vector<float> depth_m;  // z-depth along the optical axis [m]; background / far plane reads far_m
};

// External orbit view (mjCAMERA_FREE); uses the model's <visual><global fovy>.
struct FreeView {
  double lookat[3] = {0, 0, 0};  // [m] world
  double distance = 3.0;         // [m]
  double azimuth_deg = 90.0;
  double elevation_deg = -20.0;
};

// Decorations drawn into an external view (renderView with markers): arrows (e.g. the force a person applies
// to the robot) and small spheres (e.g. a predicted target). Fixed capacity, so filling and drawing them
// allocates nothing; add*() returns false (and draws nothing more) when full. World frame, SI units.
// Markers join the scene's geoms (as MuJoCo's own decorations do): lit and depth-tested like them (an arrow
// inside the trunk is hidden by it); rgba[3] < 1 is blended. Markers beyond the scene's free geom slots
// (mjvScene::maxgeom) are dropped, never written past the buffer.
struct ViewArrow {
  double from[3] = {0, 0, 0};  // [m] world: the tail
  double to[3] = {0, 0, 0};    // [m] world: the tip (the head is drawn here)
  float rgba[4] = {1, 0, 0, 1};
  double width_m = 0.02;       // [m] shaft radius; the head (the last third) is 1.75x wider
};
struct ViewSphere {
  double pos[3] = {0, 0, 0};  // [m] world
  double radius_m = 0.05;     // [m]
  float rgba[4] = {1, 1, 0, 1};
};
struct ViewSegment {  // a capsule from a to b
  double a[3] = {0, 0, 0}, b[3] = {0, 0, 0};  // [m] world
  float rgba[4] = {1, 1, 1, 1};
  double radius_m = 0.005;  // [m]
};
// The markers of the video and of the viewer (one drawer: addMarkers), fixed capacities.
struct ViewMarkers {
  static constexpr int kMaxArrows = 8;
  static constexpr int kMaxSpheres = 8;
  static constexpr int kMaxSegments = 64;
  std::array<ViewArrow, kMaxArrows> arrows{};
  std::array<ViewSphere, kMaxSpheres> spheres{};
  std::array<ViewSegment, kMaxSegments> segments{};
  int n_arrows = 0, n_spheres = 0, n_segments = 0;

  void clear() { n_arrows = n_spheres = n_segments = 0; }
  // Arrows shorter than 1 mm are skipped (no direction to draw) and count as added; so are non-finite points.
  bool addArrow(const double from[3], const double to[3], const float rgba[4], double width_m = 0.02);
  bool addSphere(const double pos[3], double radius_m, const float rgba[4]);
  bool addSegment(const double a[3], const double b[3], const float rgba[4], double radius_m);
};

// Appends the markers to a scene mjv_updateScene just made (decor geoms, as MuJoCo's own); returns how many were
// drawn (render_scene.cpp).
int addMarkers(mjvScene& scn, const ViewMarkers& markers);

// Drops the geoms of scn wholly outside the view frustum of a viewport of this aspect (render_scene.cpp); returns
// how many.
int cullOutsideFrustum(const mjModel* m, mjvScene& scn, double aspect);

// What a model camera sees at one instant, taken from mjData without any GL call (mjv_updateScene), so that
// the physics thread can take it and a render thread draw it later (Renderer::renderCamera(CameraScene&, ...)).
// The same options as Renderer::renderCamera: no skybox, shadows or reflections, sites hidden. Allocated once
// (mjv_makeScene); update() allocates nothing. m must outlive it.
// textures = false draws each textured geom in its texture's mean colour (times its own colour), as an
// untextured surface: on llvmpipe the floor's checker costs a third of a frame, and the colour segmentation looks
// for the bottle's blue, which no texture of the arena has (docs/performance.md; camera.textures turns them on).
class CameraScene {
 public:
  explicit CameraScene(const mjModel* m, bool textures = true);
  ~CameraScene();
  CameraScene(const CameraScene&) = delete;
  CameraScene& operator=(const CameraScene&) = delete;
  // Model camera cam_id in the state d (mj_forward or mj_kinematics done). d is only read (MuJoCo's API takes
  // mjData*): do not step d concurrently. Throws std::out_of_range for a camera the model does not have.
  void update(const mjData* d, int cam_id);
  int camId() const { return cam_id_; }
  // The MuJoCo scene, for a renderer of its own (the viewer draws it in its window's context).
  mjvScene& mjv() { return scn_; }

 private:
  friend class Renderer;
  const mjModel* m_;
  bool textures_;
  std::vector<std::array<float, 3>> tex_mean_;  // per texture, its mean colour in [0, 1] (textures = false)
  int cam_id_ = -1;
  mjvScene scn_;
  mjvOption opt_;
  mjvPerturb pert_;
};

// What an external view (FreeView) shows at one instant, with its markers, taken from mjData without any GL
// call, so that the physics thread can take it and a render thread draw it later
// (Renderer::renderView(ViewScene&, ...); the run's video, app/video_recorder.h). The options of the external
// views: the skybox on, no shadows or reflections (extra passes on a CPU rasteriser), sites hidden. Allocated
// once (mjv_makeScene); update() allocates nothing. m must outlive it.
class ViewScene {
 public:
  explicit ViewScene(const mjModel* m);
  ~ViewScene();
  ViewScene(const ViewScene&) = delete;
  ViewScene& operator=(const ViewScene&) = delete;
  // The view v of the state d (mj_forward or mj_kinematics done), with markers (nullptr: none). d is only
  // read: do not step it concurrently. Returns how many markers were drawn (see Renderer::renderView).
  int update(const mjData* d, const FreeView& v, const ViewMarkers* markers = nullptr);

 private:
  friend class Renderer;
  const mjModel* m_;
  bool updated_ = false;
  mjvScene scn_;
  mjvOption opt_;
  mjvPerturb pert_;
};

class Renderer {
 public:
  // m must outlive the Renderer. max_width x max_height must fit the model's offscreen buffer
  // (<visual><global offwidth/offheight>). multisamples: MSAA samples of the offscreen buffer; -1 keeps the model's <visual><quality offsamples>
  // (MuJoCo's default is 4). 0 is ~3x faster on llvmpipe and gives depth and colour from the same sample at
  // silhouettes (with MSAA, edge colours are blends but depth is one sample's).
  // Throws std::runtime_error if no GL context can be created or the size does not fit.
  Renderer(const mjModel* m, int max_width, int max_height, int multisamples = -1);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const char* backend() const;  // "egl" or "osmesa"
  // EGL on a GPU device (an EGL device with a DRM node, tried first; SAG_EGL_DEVICE=0 skips it) rather than the
  // surfaceless platform's software rasteriser.
  bool gpu() const;
  // The GL renderer string (GL_RENDERER), e.g. "llvmpipe (LLVM 15.0.6, 256 bits)" or the GPU's name.
  const std::string& device() const { return device_; }
  int maxWidth() const { return max_w_; }
  int maxHeight() const { return max_h_; }

  // Intrinsics of model camera cam_id rendered at width x height.
  CameraIntrinsics intrinsics(int cam_id, int width, int height) const;

  // Render model camera cam_id (pose from d->cam_xpos/cam_xmat, so call mj_forward/mj_kinematics first).
  // No skybox, shadows or reflections: the skybox is a box at ~0.7 far that would write depth, so with it
  // off the background is black and reads far_m exactly. Sites (markers) are hidden; geom groups 0-2 shown.
  // d is only read, but MuJoCo's mjv_updateScene takes mjData* (it may use d's scratch stack): do not step
  // d concurrently. out's buffers are reallocated only when the size changes.
  void renderCamera(const mjData* d, int cam_id, int width, int height, RgbdFrame& out);
  // The same from a scene taken earlier (possibly on another thread: render on this renderer's thread).
  // The scene is changed: the geoms wholly outside the camera's view are dropped first (frustum culling: their
  // vertices cost llvmpipe as much as the rest, and they add no pixel), and mjr_render sorts the rest.
  void renderCamera(CameraScene& scene, int width, int height, RgbdFrame& out);
  // The ground truth of what each pixel of model camera cam_id shows (MuJoCo's segmentation rendering,
  // mjRND_SEGMENT with mjRND_IDCOLOR: each geom drawn unlit in the colour of its scene id + 1): geom_id[v * width +
  // u] = the model geom there, -1 for the background or a decoration. For the simulator's tests and metrics only
  // (the robot sees rgb and depth). Use a single-sampled renderer (multisamples 0): MSAA blends ids at edges.
  void renderSegmentation(const mjData* d, int cam_id, int width, int height, std::vector<int>& geom_id);
  // Frustum culling in renderCamera and renderView (default on). Off only to show that it changes no pixel
  // (tests).
  void setFrustumCulling(bool on) { culling_ = on; }
  // How many geoms the last renderCamera or renderView dropped as outside the view.
  int lastCulled() const { return last_culled_; }
  // True when the colour and depth are read back in the buffers' own formats (RGBA8, depth 24 + stencil 8)
  // and converted here, which on llvmpipe costs half of mjr_readPixels' GL_RGB + GL_FLOAT conversion; false
  // (mjr_readPixels) for a multisampled buffer or other formats. The two give the same bytes.
  bool directReadback() const { return direct_; }
  // Off: mjr_readPixels even where the direct readback works (tests). On: only where it works.
  void setDirectReadback(bool on);

  // Render an external view (with the skybox); rgb_top_down is resized to width*height*3 (no reallocation
  // at a fixed size).
  void renderView(const mjData* d, const FreeView& v, int width, int height, std::vector<uint8_t>& rgb_top_down);
  // The same with markers drawn into the scene. Returns how many markers were drawn (fewer than given only
  // when the scene's geom buffer is full, or for arrows too short to draw).
  int renderView(const mjData* d, const FreeView& v, int width, int height, std::vector<uint8_t>& rgb_top_down,
                 const ViewMarkers& markers);
  // The same from a scene taken earlier (possibly on another thread: render on this renderer's thread).
  // The scene is changed as in renderCamera: the geoms outside the view are dropped.
  void renderView(ViewScene& scene, int width, int height, std::vector<uint8_t>& rgb_top_down);

  // Vertical field of view of the external view [deg]: the model's <visual><global fovy> (MuJoCo's free
  // camera); the horizontal one follows from the image's aspect ratio (square pixels).
  double viewFovyDeg() const { return m_->vis.global.fovy; }

  // Make this renderer's GL context current on the calling thread (done automatically by the render calls).
  void makeCurrent();

 private:
  void openGl();
  void makeMujocoContext(int multisamples);
  // The direct readback, where the offscreen buffer is single-sampled RGBA8 + depth 24 / stencil 8.
  void findDirectReadback();
  void checkSize(int width, int height, const char* what) const;
  int renderViewImpl(const mjData* d, const FreeView& v, int width, int height, std::vector<uint8_t>& rgb_top_down,
                     const ViewMarkers* markers);
  // Colour (and depth, when depth_top_down is not null) of the offscreen buffer, rows top-down.
  void readBack(int width, int height, uint8_t* rgb_top_down, float* depth_top_down);

  struct Gl;  // EGL / OSMesa handles, hidden so that GL headers stay out of the rest of the project
  std::unique_ptr<Gl> gl_;
  const mjModel* m_;
  int max_w_, max_h_;
  std::unique_ptr<ViewScene> view_scene_;   // renderView(d, ...)'s
  std::unique_ptr<CameraScene> cam_scene_;  // renderCamera(d, ...)'s
  mjrContext con_;
  bool context_made_ = false;
  void (*read_pixels_)(int, int, int, int, unsigned, unsigned, void*) = nullptr;  // glReadPixels, direct path
  bool direct_ = false;
  // Readback scratch, max size, allocated once: the direct path's buffers or mjr_readPixels'.
  std::vector<uint8_t> rgba_bottom_up_;
  std::vector<uint32_t> depth_stencil_;  // depth in the high 24 bits, bottom-up
  std::vector<uint8_t> rgb_bottom_up_;
  std::vector<float> depth_raw_;  // non-linear depth buffer in [0, 1], bottom-up
  bool culling_ = true;
  int last_culled_ = 0;
  std::string device_;
};

// Write an RGB (top-down) image as PNG. Throws std::runtime_error naming the path on failure.
void writePng(const std::string& path, const std::vector<uint8_t>& rgb, int w, int h);

// Write metric depth as a 16-bit PNG in millimetres (rows top-down). 0 marks invalid pixels: non-finite,
// <= 0, beyond the 16-bit range (65.535 m), or at/behind far_m. Pass CameraIntrinsics::far_m so that the
// background (which reads far) is written as 0; the default keeps every depth that fits.
void writeDepthPng16(const std::string& path, const std::vector<float>& depth_m, int w, int h,
                     double far_m = std::numeric_limits<double>::infinity());

// The same images encoded in memory (run.mcap): colour as "jpeg" (quality 1..100) or "png"; depth as the 16-bit
// millimetre PNG above (every depth that fits); PNG at zlib level 0..9. out is reused. Throws std::runtime_error
// if OpenCV cannot encode.
void encodeRgb(const uint8_t* rgb, int w, int h, const char* format, int jpeg_quality, int png_level,
               std::vector<uint8_t>& out);
void encodeDepthPng16(const float* depth_m, int w, int h, int level, std::vector<uint8_t>& out);

}  // namespace sag::sim
