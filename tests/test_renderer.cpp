// Physical checks of the offscreen renderer: pinhole projection, metric depth, the eye-in-hand camera of
// the arena, image/video writers. Tolerances come from the geometry (see each test).
#include "sim/renderer.h"
#include "sim/video_writer.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "support/scratch.h"

namespace {

using sag::sim::CameraIntrinsics;
using sag::sim::Renderer;
using sag::sim::RgbdFrame;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr loadModel(const std::string& rel) {
  char err[1024] = "";
  const std::string path = std::string(SAG_SOURCE_DIR) + "/" + rel;
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m) ADD_FAILURE() << "cannot load " << path << ": " << err;
  return ModelPtr(m);
}

using Vec3 = std::array<double, 3>;

// MuJoCo camera frame (x right, y up, looking along -z; columns of cam_xmat in world) -> optical frame
// (x right, y down, z forward).
Vec3 worldToOptical(const mjData* d, int cam, const Vec3& p_world) {
  const double* pos = d->cam_xpos + 3 * cam;
  const double* R = d->cam_xmat + 9 * cam;
  const Vec3 dp{p_world[0] - pos[0], p_world[1] - pos[1], p_world[2] - pos[2]};
  Vec3 c{};  // R^T dp: camera-frame coordinates
  for (int j = 0; j < 3; ++j) c[j] = R[0 + j] * dp[0] + R[3 + j] * dp[1] + R[6 + j] * dp[2];
  return {c[0], -c[1], -c[2]};
}

// World direction of the ray through pixel (u, v), scaled so that one unit along it is one metre of z-depth.
Vec3 pixelRayWorld(const mjData* d, int cam, const CameraIntrinsics& K, double u, double v) {
  const double* R = d->cam_xmat + 9 * cam;
  const Vec3 c{(u - K.cx) / K.fx, -(v - K.cy) / K.fy, -1.0};  // optical (x, y, 1) in the camera frame
  Vec3 w{};
  for (int i = 0; i < 3; ++i) w[i] = R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2];
  return w;
}

std::array<double, 2> project(const CameraIntrinsics& K, const Vec3& p_opt) {
  return {K.cx + K.fx * p_opt[0] / p_opt[2], K.cy + K.fy * p_opt[1] / p_opt[2]};
}

// z-depth of the first hit of the ray through (u, v) with a sphere (centre c, radius r), NaN if it misses.
double sphereHitDepth(const mjData* d, int cam, const CameraIntrinsics& K, double u, double v, const Vec3& c,
                      double r) {
  const double* o = d->cam_xpos + 3 * cam;
  const Vec3 dir = pixelRayWorld(d, cam, K, u, v);
  const Vec3 oc{o[0] - c[0], o[1] - c[1], o[2] - c[2]};
  const double a = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
  const double b = 2 * (dir[0] * oc[0] + dir[1] * oc[1] + dir[2] * oc[2]);
  const double cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - r * r;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0) return std::nan("");
  return (-b - std::sqrt(disc)) / (2 * a);  // the ray parameter is the z-depth by construction
}

// Pixel of colour channel ch clearly dominating the other two (saturated object against grey/black).
bool dominant(const RgbdFrame& f, int u, int v, int ch) {
  const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(v) * f.width + u)];
  const int a = p[ch], b = p[(ch + 1) % 3], c = p[(ch + 2) % 3];
  return a > 60 && a > 1.8 * b && a > 1.8 * c;
}

struct Centroid {
  double u = 0, v = 0;
  long n = 0;
};
Centroid colourCentroid(const RgbdFrame& f, int ch) {
  Centroid c;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u)
      if (dominant(f, u, v, ch)) {
        c.u += u;
        c.v += v;
        ++c.n;
      }
  if (c.n) {
    c.u /= c.n;
    c.v /= c.n;
  }
  return c;
}

float depthAt(const RgbdFrame& f, int u, int v) { return f.depth_m[static_cast<size_t>(v) * f.width + u]; }

// ---------------------------------------------------------------------------------------------------------
// Test scene: models/test_projection.xml (cameras at (0,0,1), spheres of 5 cm, wall front face at x = 3.99 m).

class ProjectionScene : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = loadModel("models/test_projection.xml").release();
    ASSERT_NE(model_, nullptr);
    data_ = mj_makeData(model_);
    mj_forward(model_, data_);
    renderer_ = new Renderer(model_, 640, 480);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
    mj_deleteData(data_);
    mj_deleteModel(model_);
  }
  int cam(const char* name) const { return mj_name2id(model_, mjOBJ_CAMERA, name); }
  Vec3 geomPos(const char* name) const {
    const int g = mj_name2id(model_, mjOBJ_GEOM, name);
    return {data_->geom_xpos[3 * g], data_->geom_xpos[3 * g + 1], data_->geom_xpos[3 * g + 2]};
  }

  static inline mjModel* model_ = nullptr;
  static inline mjData* data_ = nullptr;
  static inline Renderer* renderer_ = nullptr;
};

TEST_F(ProjectionScene, BackendIsEglOrOsMesa) {
  const std::string b = renderer_->backend();
  EXPECT_TRUE(b == "egl" || b == "osmesa") << b;
}

TEST_F(ProjectionScene, SaysWhatDrawsAndWhetherItIsAGpu) {
  // GL_RENDERER of the context; Mesa's software rasterisers are never reported as a GPU (on a machine with a GPU
  // the EGL device is tried first and named here).
  const std::string d = renderer_->device();
  EXPECT_FALSE(d.empty());
  EXPECT_NE(d, "unknown");
  if (d.find("llvmpipe") != std::string::npos || d.find("softpipe") != std::string::npos) {
    EXPECT_FALSE(renderer_->gpu()) << d;
  }
  std::printf("renderer: %s (%s%s)\n", d.c_str(), renderer_->backend(), renderer_->gpu() ? ", GPU" : "");
}

TEST_F(ProjectionScene, SphereCentreProjectsOntoItsColourCentroidWithinOnePixel) {
  // A sphere off the optical axis images as an ellipse whose centre is pushed outwards by about
  // f * tan(theta) * (r/D)^2 (< 0.2 px here, theta <= 14 deg, r/D <= 0.033): 1 px is a safe bound.
  const int c = cam("front");
  const CameraIntrinsics K = renderer_->intrinsics(c, 640, 480);
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 640, 480, f);
  ASSERT_EQ(f.width, 640);
  ASSERT_EQ(f.height, 480);

  const struct {
    const char* geom;
    int channel;
  } balls[] = {{"red_ball", 0}, {"green_ball", 1}, {"blue_ball", 2}};
  for (const auto& b : balls) {
    SCOPED_TRACE(b.geom);
    const Vec3 p = worldToOptical(data_, c, geomPos(b.geom));
    ASSERT_GT(p[2], 0.5);
    const auto uv = project(K, p);
    const Centroid cen = colourCentroid(f, b.channel);
    // Disk area from the angular radius asin(r/D) (~ pi (f r / z)^2): the blob really is the sphere.
    const double r_px = K.fy * 0.05 / p[2];
    EXPECT_NEAR(cen.n, M_PI * r_px * r_px, 0.2 * M_PI * r_px * r_px);
    EXPECT_NEAR(cen.u, uv[0], 1.0);
    EXPECT_NEAR(cen.v, uv[1], 1.0);
  }
}

TEST_F(ProjectionScene, DepthAtSphereCentreIsItsFrontSurfaceWithinOneCentimetre) {
  const int c = cam("front");
  const CameraIntrinsics K = renderer_->intrinsics(c, 640, 480);
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 640, 480, f);
  for (const char* g : {"red_ball", "green_ball", "blue_ball"}) {
    SCOPED_TRACE(g);
    const Vec3 centre = geomPos(g);
    const auto uv = project(K, worldToOptical(data_, c, centre));
    const int u = static_cast<int>(std::lround(uv[0])), v = static_cast<int>(std::lround(uv[1]));
    const double expected = sphereHitDepth(data_, c, K, u, v, centre, 0.05);
    ASSERT_TRUE(std::isfinite(expected));
    EXPECT_NEAR(depthAt(f, u, v), expected, 0.01);
  }
}

TEST_F(ProjectionScene, WallFacingTheCameraReadsItsDistanceEverywhere) {
  // Every grey pixel is the wall, a plane perpendicular to the optical axis at z = 3.99 m. Pixels next to a
  // ball are left out: at a silhouette the colour is the average of the multisamples but the depth is one
  // sample's, so a mostly-wall pixel may carry the ball's depth.
  const int c = cam("front");
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 640, 480, f);
  auto grey = [&](int u, int v) {
    const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(v) * 640 + u)];
    return std::abs(p[0] - p[1]) <= 3 && std::abs(p[1] - p[2]) <= 3;
  };
  long wall = 0, bad = 0;
  double worst = 0;
  for (int v = 1; v < 479; ++v)
    for (int u = 1; u < 639; ++u) {
      bool interior = true;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) interior = interior && grey(u + du, v + dv);
      if (!interior) continue;
      ++wall;
      const double err = std::abs(depthAt(f, u, v) - 3.99);
      worst = std::max(worst, err);
      if (err > 0.01) ++bad;
    }
  EXPECT_GT(wall, 0.95 * 640 * 480);
  EXPECT_EQ(bad, 0) << "worst error " << worst << " m";
}

TEST_F(ProjectionScene, WithoutMultisamplingEveryGreyPixelIsWallDepth) {
  // Single-sample rendering: colour and depth of a pixel come from the same surface, silhouettes included.
  Renderer single(model_, 640, 480, 0);
  const int c = cam("front");
  const CameraIntrinsics K = single.intrinsics(c, 640, 480);
  RgbdFrame f;
  single.renderCamera(data_, c, 640, 480, f);
  long bad = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(v) * 640 + u)];
      const bool grey = std::abs(p[0] - p[1]) <= 3 && std::abs(p[1] - p[2]) <= 3;
      if (grey && std::abs(depthAt(f, u, v) - 3.99) > 0.01) ++bad;
    }
  EXPECT_EQ(bad, 0);
  const Centroid red = colourCentroid(f, 0);
  const auto uv = project(K, worldToOptical(data_, c, geomPos("red_ball")));
  EXPECT_NEAR(red.u, uv[0], 1.0);
  EXPECT_NEAR(red.v, uv[1], 1.0);
}

TEST_F(ProjectionScene, SlantedWallDepthFollowsThePinholeModelAtEveryPixel) {
  // The "oblique" camera is yawed 40 deg: z-depth varies across the image as t = (3.99 - x_cam) / ray_x,
  // which checks fx = fy, cx, cy, the camera pose and the depth linearisation at once.
  const int c = cam("oblique");
  const CameraIntrinsics K = renderer_->intrinsics(c, 640, 480);
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 640, 480, f);
  const double x0 = data_->cam_xpos[3 * c];
  double worst = 0, zmin = 1e9, zmax = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Vec3 dir = pixelRayWorld(data_, c, K, u, v);
      const double expected = (3.99 - x0) / dir[0];
      zmin = std::min(zmin, expected);
      zmax = std::max(zmax, expected);
      worst = std::max(worst, std::abs(depthAt(f, u, v) - expected));
    }
  EXPECT_GT(zmax - zmin, 2.0);  // the slant really spans metres of depth
  EXPECT_LT(worst, 0.01);
}

TEST_F(ProjectionScene, EmptyViewReadsTheFarPlaneEverywhere) {
  // Turn the camera round (in a copy of the state) to look along -x, where the scene has nothing.
  const int c = cam("front");
  DataPtr d(mj_makeData(model_));
  mj_forward(model_, d.get());
  // Camera axes in world: x = +y (right), y = +z (up), z = +x, so it looks along -x.
  const double R[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
  for (int i = 0; i < 9; ++i) d->cam_xmat[9 * c + i] = R[i];
  RgbdFrame f;
  renderer_->renderCamera(d.get(), c, 320, 240, f);
  const float far = static_cast<float>(renderer_->intrinsics(c, 320, 240).far_m);
  long not_far = 0;
  for (float z : f.depth_m) not_far += (z != far);
  EXPECT_EQ(not_far, 0);
}

TEST_F(ProjectionScene, FrameBuffersAreReusedAtAFixedSize) {
  const int c = cam("front");
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 320, 240, f);
  const uint8_t* rgb = f.rgb.data();
  const float* depth = f.depth_m.data();
  renderer_->renderCamera(data_, c, 320, 240, f);
  EXPECT_EQ(f.rgb.data(), rgb);
  EXPECT_EQ(f.depth_m.data(), depth);
  EXPECT_EQ(f.rgb.size(), 320u * 240u * 3u);
  EXPECT_EQ(f.depth_m.size(), 320u * 240u);
}

TEST_F(ProjectionScene, RequestLargerThanTheOffscreenBufferIsRejected) {
  // test_projection.xml sets offwidth/offheight 640x480.
  try {
    Renderer too_big(model_, 1280, 720);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("offwidth"), std::string::npos) << e.what();
  }
  RgbdFrame f;
  EXPECT_THROW(renderer_->renderCamera(data_, cam("front"), 800, 600, f), std::invalid_argument);
}

TEST_F(ProjectionScene, PngFilesKeepColoursAndMillimetreDepth) {
  const int c = cam("front");
  const CameraIntrinsics K = renderer_->intrinsics(c, 640, 480);
  RgbdFrame f;
  renderer_->renderCamera(data_, c, 640, 480, f);
  const std::string dir = sag::test::scratchDir().string();
  const std::string rgb_path = dir + "/sag_test_renderer_rgb.png", depth_path = dir + "/sag_test_renderer_d.png";
  sag::sim::writePng(rgb_path, f.rgb, 640, 480);
  sag::sim::writeDepthPng16(depth_path, f.depth_m, 640, 480, K.far_m);

  const cv::Mat bgr = cv::imread(rgb_path, cv::IMREAD_COLOR);
  ASSERT_EQ(bgr.rows, 480);
  const cv::Vec3b centre = bgr.at<cv::Vec3b>(240, 320);  // red ball on the optical axis
  EXPECT_GT(centre[2], 150);                              // OpenCV order is B, G, R
  EXPECT_LT(centre[0], 60);

  const cv::Mat mm = cv::imread(depth_path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mm.type(), CV_16UC1);
  EXPECT_NEAR(mm.at<uint16_t>(240, 320), 1950, 10);  // front of the red ball: 2.00 - 0.05 m
  EXPECT_NEAR(mm.at<uint16_t>(10, 10), 3990, 10);    // wall

  EXPECT_THROW(sag::sim::writePng("/nonexistent_dir/x.png", f.rgb, 640, 480), std::runtime_error);
  std::filesystem::remove(rgb_path);
  std::filesystem::remove(depth_path);
}

// ---------------------------------------------------------------------------------------------------------
// The arena and the robot's eye-in-hand camera.

class EyeInHand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = loadModel("models/scene_arena.xml").release();
    ASSERT_NE(model_, nullptr);
    data_ = mj_makeData(model_);
    cam_ = mj_name2id(model_, mjOBJ_CAMERA, "eye_in_hand");
    ASSERT_GE(cam_, 0);
    mj_forward(model_, data_);
    placeBottleOnOpticalAxis(kBottleDistance);
    renderer_ = new Renderer(model_, 640, 480);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
    mj_deleteData(data_);
    mj_deleteModel(model_);
  }

  // Put the bottle `dist` metres along the optical axis with its axis along the image's vertical, so that
  // the central ray meets the cylinder wall head-on at dist - radius.
  static void placeBottleOnOpticalAxis(double dist) {
    const double* p = data_->cam_xpos + 3 * cam_;
    const double* R = data_->cam_xmat + 9 * cam_;
    const Vec3 x{R[0], R[3], R[6]}, y{R[1], R[4], R[7]}, z{R[2], R[5], R[8]};  // camera axes in world
    const int jnt = mj_name2id(model_, mjOBJ_JOINT, "bottle");
    ASSERT_GE(jnt, 0);
    double* q = data_->qpos + model_->jnt_qposadr[jnt];
    for (int i = 0; i < 3; ++i) q[i] = p[i] - dist * z[i];
    // Bottle frame: x = camera x, y = optical axis (-z), z = camera up (y): right-handed.
    const double M[9] = {x[0], -z[0], y[0], x[1], -z[1], y[1], x[2], -z[2], y[2]};
    mju_mat2Quat(q + 3, M);
    mj_forward(model_, data_);
  }

  static constexpr double kBottleDistance = 1.0;  // [m] along the optical axis
  static constexpr double kBottleRadius = 0.033;  // [m] scene_arena.xml
  static inline mjModel* model_ = nullptr;
  static inline mjData* data_ = nullptr;
  static inline Renderer* renderer_ = nullptr;
  static inline int cam_ = -1;
};

TEST_F(EyeInHand, FocalLengthFollowsFromThe43DegreeVerticalFieldOfView) {
  const CameraIntrinsics K = renderer_->intrinsics(cam_, 640, 480);
  const double f = 240.0 / std::tan(21.5 * M_PI / 180.0);
  EXPECT_NEAR(f, 609.3, 0.05);
  EXPECT_NEAR(K.fy, f, 1e-9);
  EXPECT_DOUBLE_EQ(K.fx, K.fy);  // square pixels, not derived from the width
  EXPECT_DOUBLE_EQ(K.cx, 319.5);
  EXPECT_DOUBLE_EQ(K.cy, 239.5);
  EXPECT_DOUBLE_EQ(K.near_m, model_->vis.map.znear * model_->stat.extent);
  EXPECT_DOUBLE_EQ(K.far_m, model_->vis.map.zfar * model_->stat.extent);
  EXPECT_LT(K.near_m, 0.2);  // the bottle at 1 m must lie between the clipping planes
  EXPECT_GT(K.far_m, 2.0);
}

TEST_F(EyeInHand, HalfResolutionHalvesTheFocalLengthAndKeepsTheImageCentre) {
  const CameraIntrinsics K1 = renderer_->intrinsics(cam_, 640, 480);
  const CameraIntrinsics K2 = renderer_->intrinsics(cam_, 320, 240);
  EXPECT_NEAR(K2.fx, 0.5 * K1.fx, 1e-9);
  EXPECT_NEAR(K2.fy, 0.5 * K1.fy, 1e-9);
  EXPECT_DOUBLE_EQ(K2.cx, 159.5);
  EXPECT_DOUBLE_EQ(K2.cy, 119.5);
  // The same ray lands on the same spot of the image: pixel edges scale, (u + 0.5) halves.
  const Vec3 p{0.21, -0.13, 1.7};
  const auto a = project(K1, p), b = project(K2, p);
  EXPECT_NEAR(b[0] + 0.5, 0.5 * (a[0] + 0.5), 1e-9);
  EXPECT_NEAR(b[1] + 0.5, 0.5 * (a[1] + 0.5), 1e-9);
}

TEST_F(EyeInHand, BottleOneMetreAheadIsBlueAtTheImageCentre) {
  RgbdFrame f;
  renderer_->renderCamera(data_, cam_, 640, 480, f);
  const CameraIntrinsics K = renderer_->intrinsics(cam_, 640, 480);
  // Non-empty: not a uniform image.
  int lo = 255, hi = 0;
  for (uint8_t c : f.rgb) {
    lo = std::min<int>(lo, c);
    hi = std::max<int>(hi, c);
  }
  EXPECT_GT(hi - lo, 50);

  const int bottle = mj_name2id(model_, mjOBJ_BODY, "bottle");
  const Vec3 centre{data_->xpos[3 * bottle], data_->xpos[3 * bottle + 1], data_->xpos[3 * bottle + 2]};
  const Vec3 p = worldToOptical(data_, cam_, centre);
  EXPECT_NEAR(p[2], kBottleDistance, 1e-9);
  const auto uv = project(K, p);
  EXPECT_NEAR(uv[0], K.cx, 1e-6);
  EXPECT_NEAR(uv[1], K.cy, 1e-6);

  // The 6x6 pixels around the projected centre are all bottle blue.
  for (int v = 237; v <= 242; ++v)
    for (int u = 317; u <= 322; ++u) EXPECT_TRUE(dominant(f, u, v, 2)) << "pixel " << u << "," << v;
  // The blue blob (the bottle body; its white cap is excluded) is centred on the projection: the body is
  // symmetric about the optical axis, so within a pixel.
  const Centroid blue = colourCentroid(f, 2);
  const double w_px = 2 * kBottleRadius / (kBottleDistance - kBottleRadius) * K.fx;  // ~41 px
  const double h_px = 0.20 / kBottleDistance * K.fy;                                  // ~122 px
  EXPECT_NEAR(blue.n, w_px * h_px, 0.15 * w_px * h_px);
  EXPECT_NEAR(blue.u, uv[0], 1.0);
  EXPECT_NEAR(blue.v, uv[1], 1.0);
}

TEST_F(EyeInHand, DepthAtBottleCentreIsOneMetreMinusItsRadius) {
  RgbdFrame f;
  renderer_->renderCamera(data_, cam_, 640, 480, f);
  for (int v = 239; v <= 240; ++v)
    for (int u = 319; u <= 320; ++u)
      EXPECT_NEAR(depthAt(f, u, v), kBottleDistance - kBottleRadius, 0.01) << "pixel " << u << "," << v;
}

TEST_F(EyeInHand, HalfResolutionFrameSeesTheSameBottleAtTheSameDepth) {
  RgbdFrame f;
  renderer_->renderCamera(data_, cam_, 320, 240, f);
  ASSERT_EQ(f.width, 320);
  for (int v = 119; v <= 120; ++v)
    for (int u = 159; u <= 160; ++u) {
      EXPECT_TRUE(dominant(f, u, v, 2)) << "pixel " << u << "," << v;
      EXPECT_NEAR(depthAt(f, u, v), kBottleDistance - kBottleRadius, 0.01) << "pixel " << u << "," << v;
    }
  const Centroid blue = colourCentroid(f, 2);
  EXPECT_NEAR(blue.u, 159.5, 1.0);
  EXPECT_NEAR(blue.v, 119.5, 1.0);
}

TEST_F(EyeInHand, ExternalViewOfTheRobotRenders) {
  sag::sim::FreeView view;
  view.lookat[0] = data_->xpos[3];  // world body 0; body 1 is the trunk
  view.lookat[2] = 0.6;
  view.distance = 3.0;
  std::vector<uint8_t> rgb;
  renderer_->renderView(data_, view, 640, 360, rgb);
  ASSERT_EQ(rgb.size(), 640u * 360u * 3u);
  int lo = 255, hi = 0;
  for (uint8_t c : rgb) {
    lo = std::min<int>(lo, c);
    hi = std::max<int>(hi, c);
  }
  EXPECT_GT(hi - lo, 50);
}

// Turn the whole robot (free base) so that the eye-in-hand camera looks along heading yaw, tilt below the
// horizon, and put the bottle upright 1 m ahead, straddling the image's left edge (its axis 0.53 m to the left
// of the optical axis, where the edge lies at 320 / fx = 0.525 m).
void pointCameraWithBottleAtLeftEdge(const mjModel* m, mjData* d, int cam, double yaw, double tilt) {
  mj_resetData(m, d);
  mj_forward(m, d);
  const double* Rc = d->cam_xmat + 9 * cam;
  const double fwd[3] = {std::cos(tilt) * std::cos(yaw), std::cos(tilt) * std::sin(yaw), -std::sin(tilt)};
  const double x[3] = {std::sin(yaw), -std::cos(yaw), 0}, z[3] = {-fwd[0], -fwd[1], -fwd[2]};
  double y[3];
  mju_cross(y, z, x);
  const double Rd[9] = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
  double Q[9];
  mju_mulMatMatT(Q, Rd, Rc, 3, 3, 3);  // the base starts unrotated: its orientation is Rd Rc^T
  mju_mat2Quat(d->qpos + 3, Q);
  mj_forward(m, d);
  const int jnt = mj_name2id(m, mjOBJ_JOINT, "bottle");
  double* q = d->qpos + m->jnt_qposadr[jnt];
  for (int i = 0; i < 3; ++i) q[i] = d->cam_xpos[3 * cam + i] + fwd[i] - 0.53 * x[i];
  q[3] = 1, q[4] = q[5] = q[6] = 0;
  mj_forward(m, d);
}

// Frustum culling and the direct readback are speed-ups that must not change a pixel: the arena from 12
// headings and 2 tilts, with the bottle straddling the left edge, gives bit-identical colour and depth with each
// of them off. And culling does drop geoms (people, walls, furniture behind or beside the camera).
TEST_F(EyeInHand, DroppingTheGeomsOutsideTheViewAndTheDirectReadbackChangeNoPixel) {
  Renderer r(model_, 640, 480, 0);
  if (r.device().find("llvmpipe") != std::string::npos) {
    EXPECT_TRUE(r.directReadback());
  }
  DataPtr d(mj_makeData(model_));
  RgbdFrame ref, no_cull, no_direct;
  int views = 0, culled = 0, edge_blue = 0;
  for (int k = 0; k < 12; ++k) {
    for (double tilt : {0.0, 0.2}) {
      pointCameraWithBottleAtLeftEdge(model_, d.get(), cam_, k * M_PI / 6, tilt);
      r.renderCamera(d.get(), cam_, 640, 480, ref);
      culled += r.lastCulled();
      r.setFrustumCulling(false);
      r.renderCamera(d.get(), cam_, 640, 480, no_cull);
      EXPECT_EQ(r.lastCulled(), 0);
      r.setFrustumCulling(true);
      r.setDirectReadback(false);
      r.renderCamera(d.get(), cam_, 640, 480, no_direct);
      r.setDirectReadback(true);
      EXPECT_TRUE(ref.rgb == no_cull.rgb && ref.depth_m == no_cull.depth_m) << "culling, view " << k << "/" << tilt;
      EXPECT_TRUE(ref.rgb == no_direct.rgb && ref.depth_m == no_direct.depth_m)
          << "readback, view " << k << "/" << tilt;
      edge_blue += dominant(ref, 2, 239, 2);
      ++views;
    }
  }
  EXPECT_EQ(edge_blue, views);     // the bottle does straddle the edge, its centre beyond it
  EXPECT_GT(culled, 10 * views);    // the arena has ~70 geoms; a camera sees a fraction of them
  std::printf("frustum culling: %.1f geoms dropped a view on average; bottle at the edge in %d of %d views\n",
              static_cast<double>(culled) / views, edge_blue, views);

  // The external view (the video's, with the skybox) the same with either off, from 8 azimuths around the
  // robot, close enough that some of the arena lies behind or beside it.
  sag::sim::FreeView view;
  view.lookat[2] = 0.6;
  view.distance = 2.0;
  std::vector<uint8_t> a, b, c;
  int view_culled = 0;
  for (int k = 0; k < 8; ++k) {
    view.azimuth_deg = 45.0 * k;
    r.renderView(d.get(), view, 640, 360, a);
    view_culled += r.lastCulled();
    r.setFrustumCulling(false);
    r.renderView(d.get(), view, 640, 360, b);
    r.setFrustumCulling(true);
    r.setDirectReadback(false);
    r.renderView(d.get(), view, 640, 360, c);
    r.setDirectReadback(true);
    EXPECT_TRUE(a == b) << "culling, azimuth " << view.azimuth_deg;
    EXPECT_TRUE(a == c) << "readback, azimuth " << view.azimuth_deg;
  }
  EXPECT_GT(view_culled, 8);
}

// ---------------------------------------------------------------------------------------------------------

TEST(VideoWriter, WritesAnMp4ThroughFfmpeg) {
  const std::string path = sag::test::scratchPath("sag_test_renderer.mp4");
  sag::sim::VideoWriter vw;
  std::string err;
  if (!vw.open(path, 64, 48, 25.0, &err)) GTEST_SKIP() << err;
  std::vector<uint8_t> frame(64 * 48 * 3);
  for (int i = 0; i < 25; ++i) {
    for (size_t k = 0; k < frame.size(); ++k) frame[k] = static_cast<uint8_t>(k * 7 + i * 13);
    vw.write(frame);
  }
  EXPECT_EQ(vw.framesWritten(), 25);
  EXPECT_TRUE(vw.close());
  EXPECT_GT(std::filesystem::file_size(path), 0u);
  std::filesystem::remove(path);
  std::filesystem::remove(vw.logPath());
}

// The frames are piped as I420 converted here: the colours come back from the file (a swapped U and V plane
// would turn red into blue), within the round trip's rounding (limited-range 8-bit YUV, 4:2:0 chroma on
// quadrants 16 px wide, x264 at CRF 23 on flat colour: a few levels), for the fastest and the default preset.
TEST(VideoWriter, TheColoursComeBackFromTheFile) {
  const int w = 128, h = 96;
  const uint8_t colours[4][3] = {{200, 30, 30}, {30, 180, 40}, {40, 50, 210}, {128, 128, 128}};
  for (const char* preset : {"ultrafast", "superfast"}) {
    const std::string path = sag::test::scratchPath(std::string("colours_") + preset + ".mp4");
    sag::sim::VideoWriter vw;
    std::string err;
    if (!vw.open(path, w, h, 25.0, &err, preset)) GTEST_SKIP() << err;
    std::vector<uint8_t> frame(3 * w * h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        for (int c = 0; c < 3; ++c) frame[3 * (v * w + u) + c] = colours[(v >= h / 2) * 2 + (u >= w / 2)][c];
    for (int i = 0; i < 10; ++i) vw.write(frame);
    ASSERT_TRUE(vw.close());
    const std::string raw = path + ".rgb";
    const std::string cmd = "ffmpeg -hide_banner -loglevel error -i '" + path + "' -f rawvideo -pix_fmt rgb24 -y '" +
                            raw + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::FILE* f = std::fopen(raw.c_str(), "rb");
    ASSERT_NE(f, nullptr);
    std::vector<uint8_t> back(10 * frame.size() + 1);
    const size_t got = std::fread(back.data(), 1, back.size(), f);
    std::fclose(f);
    EXPECT_EQ(got, 10 * frame.size()) << preset << ": 10 frames back";
    for (int q = 0; q < 4; ++q) {
      const int u = (q % 2) * w / 2 + w / 4, v = (q / 2) * h / 2 + h / 4;  // each quadrant's centre
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(back[3 * (v * w + u) + c], colours[q][c], 6) << preset << ", quadrant " << q << ", channel " << c;
    }
    std::filesystem::remove(path);
    std::filesystem::remove(raw);
    std::filesystem::remove(vw.logPath());
  }
}

TEST(VideoWriter, AnUnknownPresetIsRefusedWithTheKnownOnes) {
  sag::sim::VideoWriter vw;
  std::string err;
  EXPECT_FALSE(vw.open(sag::test::scratchPath("preset.mp4"), 64, 48, 25.0, &err, "warpspeed"));
  EXPECT_NE(err.find("'warpspeed'"), std::string::npos) << err;
  EXPECT_NE(err.find("ultrafast, superfast, veryfast"), std::string::npos) << err;
  EXPECT_FALSE(vw.isOpen());
}

TEST(VideoWriter, OddFrameSizeIsRefusedWithAReason) {
  sag::sim::VideoWriter vw;
  std::string err;
  EXPECT_FALSE(vw.open(sag::test::scratchPath("odd.mp4"), 65, 48, 25.0, &err));
  EXPECT_NE(err.find("even"), std::string::npos) << err;
}

TEST(VideoWriter, MissingFfmpegIsReportedNotFatal) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent", 1);
  sag::sim::VideoWriter vw;
  std::string err;
  const bool ok = vw.open(sag::test::scratchPath("none.mp4"), 64, 48, 25.0, &err);
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(ok);
  EXPECT_NE(err.find("ffmpeg"), std::string::npos) << err;
  vw.write(std::vector<uint8_t>(64 * 48 * 3));  // harmless when not open
  EXPECT_FALSE(vw.close());
}

}  // namespace
