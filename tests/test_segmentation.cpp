// Physical checks of the colour segmentation (vision/segmentation.h): the blue bottle rendered by the robot's
// eye-in-hand camera in the arena, and synthetic images for the properties rendering cannot isolate.
// Ground truth comes from the geometry only: the bottle's body pose, its cylinder (radius 0.033 m,
// half-height 0.10 m, scene_arena.xml), the camera pose (mjData cam_xpos/cam_xmat) and the intrinsics. No
// renderer segmentation is used anywhere.
#include "robot/vision/segmentation.h"
#include "robot/vision/self_mask.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sim/renderer.h"
#include "sim/world.h"
#include "support/alloc_counter.h"

namespace {

using sag::JointVector;
using sag::sim::RgbdFrame;
using sag::vision::CameraIntrinsics;
using sag::vision::ColorSegmenter;
using sag::vision::Detection;
using sag::vision::SegmentationParams;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr int kW = 640, kH = 480;
constexpr double kRadius = 0.033;     // bottle body cylinder radius [m] (scene_arena.xml)
constexpr double kHalfHeight = 0.10;  // [m]
constexpr double kCapRadius = 0.014, kCapTop = 0.116;  // white cap on top, not blue [m]

// The bottle's colour as the material defines it, in 8-bit RGB (unlit): 0.05 0.20 0.85.
constexpr uint8_t kBlue[3] = {13, 51, 217};

// ---------------------------------------------------------------------------------------------------------
// The arena from the eye-in-hand camera, robot in its home pose.

class Arena : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new sag::sim::World(std::string(SAG_SOURCE_DIR) + "/models/scene_arena.xml");
    setHomePose(0.0);
    cam_ = mj_name2id(world_->model(), mjOBJ_CAMERA, "eye_in_hand");
    ASSERT_GE(cam_, 0);
    renderer_ = new sag::sim::Renderer(world_->model(), kW, kH);
    K_ = renderer_->intrinsics(cam_, kW, kH);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
    delete world_;
    world_ = nullptr;
  }
  void SetUp() override {
    // Each test starts from the home pose, the stool at its default place and the bottle on it.
    setHomePose(0.0);
    world_->setStaticBodyPosition("stool", Vector3d(1.6, 0.3, 0.0));
    world_->setFreeBodyPosition("bottle", Vector3d(1.6, 0.3, 0.60));
    world_->forward();
  }

  // Base at 0.5 m, heading yaw; legs (0, 0.9, -1.8) x4; arm home; gripper open.
  static void setHomePose(double yaw) {
    world_->setBasePose(Vector3d(0, 0, 0.5), yaw);
    JointVector q = JointVector::Zero();
    for (int l = 0; l < 4; ++l) {
      q[3 * l + 0] = 0.0;
      q[3 * l + 1] = 0.9;
      q[3 * l + 2] = -1.8;
    }
    const double arm[7] = {0, 0.2618, 3.1416, -2.2689, 0, 0.9599, 1.5708};
    for (int i = 0; i < 7; ++i) q[sag::kArmJoint + i] = arm[i];
    q[sag::kGripperJoint] = q[sag::kGripperJoint + 1] = 0.0425;
    world_->setJointPositions(q);
    world_->forward();
  }

  // Camera optical frame: origin and world <- optical rotation (MuJoCo camera frame * diag(1, -1, -1)).
  static Vector3d camPos() {
    const double* p = world_->data()->cam_xpos + 3 * cam_;
    return {p[0], p[1], p[2]};
  }
  static Eigen::Matrix3d camRot() {
    const double* R = world_->data()->cam_xmat + 9 * cam_;
    Eigen::Matrix3d Rc;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rc(i, j) = R[3 * i + j];
    return Rc * Vector3d(1, -1, -1).asDiagonal();
  }
  static Vector3d toOptical(const Vector3d& p_world) { return camRot().transpose() * (p_world - camPos()); }
  static Vector2d projectWorld(const Vector3d& p_world) { return K_.project(toOptical(p_world)); }

  // Put the (upright) bottle's centre on the ray through pixel (u, v) at z-depth Z; returns its position.
  static Vector3d placeBottleAtPixel(double u, double v, double Z) {
    const Vector3d p = camPos() + camRot() * K_.deproject(u, v, Z);
    placeBottle(p);
    return p;
  }
  static void placeBottle(const Vector3d& p) {
    world_->setFreeBodyPosition("bottle", p);  // identity orientation: upright
    world_->forward();
  }
  static Vector3d bottlePos() {
    const int b = mj_name2id(world_->model(), mjOBJ_BODY, "bottle");
    const double* x = world_->data()->xpos + 3 * b;
    return {x[0], x[1], x[2]};
  }
  static void render(RgbdFrame& f) { renderer_->renderCamera(world_->data(), cam_, kW, kH, f); }

  // z-depth at which the ray through pixel (u, v) first meets an upright cylinder (centre c, radius r,
  // half-height hh), NaN if it misses. The ray is scaled so that its parameter is the z-depth.
  static double cylinderHitDepth(double u, double v, const Vector3d& c, double r, double hh) {
    const Vector3d o = camPos();
    const Vector3d dir = camRot() * K_.deproject(u, v, 1.0);
    double best = std::nan("");
    auto consider = [&](double t) {
      if (t > 0 && !(t >= best)) best = t;
    };
    // Side wall.
    const double dx = o.x() - c.x(), dy = o.y() - c.y();
    const double a = dir.x() * dir.x() + dir.y() * dir.y();
    const double b = 2 * (dir.x() * dx + dir.y() * dy);
    const double cc = dx * dx + dy * dy - r * r;
    const double disc = b * b - 4 * a * cc;
    if (a > 0 && disc >= 0) {
      for (double t : {(-b - std::sqrt(disc)) / (2 * a), (-b + std::sqrt(disc)) / (2 * a)}) {
        const double z = o.z() + t * dir.z() - c.z();
        if (std::abs(z) <= hh) consider(t);
      }
    }
    // End caps.
    if (std::abs(dir.z()) > 1e-12) {
      for (double zc : {c.z() - hh, c.z() + hh}) {
        const double t = (zc - o.z()) / dir.z();
        const double px = o.x() + t * dir.x() - c.x(), py = o.y() + t * dir.y() - c.y();
        if (px * px + py * py <= r * r) consider(t);
      }
    }
    return best;
  }

  // The white cap (a cylinder on the body's top face) of the bottle whose body centre is c.
  static double capHitDepth(double u, double v, const Vector3d& c, double grow = 0) {
    return cylinderHitDepth(u, v, c + Vector3d(0, 0, 0.5 * (kHalfHeight + kCapTop)), kCapRadius + grow,
                            0.5 * (kCapTop - kHalfHeight) + grow);
  }
  // z-depth of the blue body seen through pixel (u, v): the body is hit and the cap is not in front of it.
  static double bodyVisibleDepth(double u, double v, const Vector3d& c) {
    const double t = cylinderHitDepth(u, v, c, kRadius, kHalfHeight);
    const double t_cap = capHitDepth(u, v, c);
    return std::isfinite(t) && !(t_cap < t) ? t : std::nan("");
  }
  // Bounding box (continuous image coordinates) of the silhouette of the bottle's blue body at world
  // position c. The body is the convex hull of its two rim circles, and a projection (points in front of
  // the camera) maps a convex hull to the convex hull of the projections: the silhouette's extremes are
  // extremes of the projected rims. The white cap can hide the blue top rim where it projects above it:
  // those rim points are left out (they project inside the cap's own silhouette).
  struct Box {
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    Vector2d centre() const { return {0.5 * (u0 + u1), 0.5 * (v0 + v1)}; }
  };
  static Box silhouetteBox(const Vector3d& c) {
    Box b;
    for (int k = 0; k < 3600; ++k) {
      const double th = 2 * M_PI * k / 3600;
      for (double z : {-kHalfHeight, kHalfHeight}) {
        const Vector3d p = c + Vector3d(kRadius * std::cos(th), kRadius * std::sin(th), z);
        const Vector2d uv = projectWorld(p);
        // Hidden if the ray to this rim point meets the cap first.
        const double cap_t = capHitDepth(uv.x(), uv.y(), c);
        if (std::isfinite(cap_t) && cap_t < toOptical(p).z()) continue;
        b.u0 = std::min(b.u0, uv.x());
        b.u1 = std::max(b.u1, uv.x());
        b.v0 = std::min(b.v0, uv.y());
        b.v1 = std::max(b.v1, uv.y());
      }
    }
    return b;
  }

  static inline sag::sim::World* world_ = nullptr;
  static inline sag::sim::Renderer* renderer_ = nullptr;
  static inline int cam_ = -1;
  static inline CameraIntrinsics K_;
};

// The camera looks forward and a little down from about 0.94 m; the gripper fills the bottom of the image.
TEST_F(Arena, HomePoseCameraLooksForwardSlightlyDown) {
  const Vector3d z_opt = camRot().col(2);
  EXPECT_GT(z_opt.x(), 0.95);
  EXPECT_LT(z_opt.z(), 0.0);
  EXPECT_GT(camPos().z(), 0.8);
  EXPECT_NEAR(K_.fx, 240.0 / std::tan(21.5 * M_PI / 180.0), 1e-6);
}

// Every pixel where the rendered depth is the bottle's body (analytic ray/cylinder hit) falls inside the
// default HSV box, and no other pixel does: the thresholds select the bottle and nothing else, on the lit
// and on the shaded side, near and far, whichever way the robot faces (the sun comes from one direction).
// The self mask computed from the model (rays against the geoms carried with the camera, fingers open) is where
// the rendered camera sees its own gripper nearer than the D435i's 0.2 m minimum depth: the two agree but for
// the silhouettes' pixels (rasterised coverage against one ray through the pixel centre).
TEST_F(Arena, TheSelfMaskIsWhereTheCameraSeesItsOwnGripperTooNearForADepth) {
  constexpr double kMinDepth = 0.2;
  RgbdFrame f;
  render(f);
  const std::vector<uint8_t> mask = sag::vision::gripperSelfMask(world_->model(), cam_, K_, kMinDepth);
  ASSERT_EQ(mask.size(), static_cast<size_t>(kW * kH));
  int both = 0, only_mask = 0, only_render = 0;
  for (int i = 0; i < kW * kH; ++i) {
    const bool rendered = f.depth_m[i] < kMinDepth;
    both += rendered && mask[i];
    only_mask += !rendered && mask[i];
    only_render += rendered && !mask[i];
  }
  EXPECT_GT(both, 1000);  // the fingers are in view
  // Intersection over union: the outline's pixels are at most ~2 per row of each finger.
  EXPECT_GT(static_cast<double>(both) / (both + only_mask + only_render), 0.97)
      << both << " both, " << only_mask << " mask only, " << only_render << " rendered only";
}

TEST_F(Arena, DefaultHsvBoxSelectsExactlyTheBottleBody) {
  const SegmentationParams p;
  cv::Mat hsv;
  RgbdFrame f;
  int h_lo = 255, h_hi = 0, s_lo = 255, s_hi = 0, v_lo = 255, v_hi = 0, s_other_hi = 0;
  for (double yaw : {0.0, 1.57, 3.14, 4.71}) {
    for (double Z : {0.6, 1.0, 2.0, 3.0}) {
      SCOPED_TRACE("yaw " + std::to_string(yaw) + " Z " + std::to_string(Z));
      setHomePose(yaw);
      world_->setStaticBodyPosition("stool", Vector3d(10, 10, 0));  // out of the room: only the bottle
      const Vector3d c = placeBottleAtPixel(300.0, 230.0, Z);
      render(f);
      cv::cvtColor(cv::Mat(kH, kW, CV_8UC3, f.rgb.data()), hsv, cv::COLOR_RGB2HSV);
      long body = 0, body_in = 0, other_in = 0;
      for (int v = 0; v < kH; ++v)
        for (int u = 0; u < kW; ++u) {
          const cv::Vec3b x = hsv.at<cv::Vec3b>(v, u);
          const bool in = x[0] >= p.h_min && x[0] <= p.h_max && x[1] >= p.s_min && x[1] <= p.s_max &&
                          x[2] >= p.v_min && x[2] <= p.v_max;
          const double t = bodyVisibleDepth(u, v, c);
          const double z = f.depth_m[static_cast<size_t>(v) * kW + u];
          if (std::isfinite(t) && std::abs(z - t) < 0.005) {  // this pixel shows the bottle's body
            ++body;
            body_in += in;
            h_lo = std::min<int>(h_lo, x[0]), h_hi = std::max<int>(h_hi, x[0]);
            s_lo = std::min<int>(s_lo, x[1]), s_hi = std::max<int>(s_hi, x[1]);
            v_lo = std::min<int>(v_lo, x[2]), v_hi = std::max<int>(v_hi, x[2]);
          } else if (!std::isfinite(cylinderHitDepth(u, v, c, kRadius + 0.003, kHalfHeight + 0.003)) &&
                     !std::isfinite(capHitDepth(u, v, c, 0.003))) {
            other_in += in;  // clearly not the bottle (the ray misses a slightly larger bottle)
            s_other_hi = std::max<int>(s_other_hi, x[1]);
          }
        }
      const double w_px = 2 * kRadius * K_.fx / Z, h_px = 2 * kHalfHeight * K_.fy / Z;
      EXPECT_GT(body, 0.7 * w_px * h_px);  // the bottle is really in view
      EXPECT_EQ(body_in, body);
      EXPECT_EQ(other_in, 0);
    }
  }
  // Measured range (reported in segmentation.h): hue and saturation are those of the material, the value
  // spans the shaded to the lit side. The default box has a wide margin on every side.
  RecordProperty("bottle_hsv", "H " + std::to_string(h_lo) + "-" + std::to_string(h_hi) + " S " +
                                   std::to_string(s_lo) + "-" + std::to_string(s_hi) + " V " +
                                   std::to_string(v_lo) + "-" + std::to_string(v_hi));
  std::printf("bottle body HSV: H %d-%d S %d-%d V %d-%d; max S elsewhere %d\n", h_lo, h_hi, s_lo, s_hi, v_lo,
              v_hi, s_other_hi);
  EXPECT_GE(h_lo, p.h_min + 5);
  EXPECT_LE(h_hi, p.h_max - 5);
  EXPECT_GE(s_lo, p.s_min + 50);
  EXPECT_GE(v_lo, p.v_min + 20);
}

struct Placement {
  double u, v, Z;  // pixel the bottle's centre projects to, and its z-depth [px, px, m]
};

class ArenaPlacement : public Arena, public ::testing::WithParamInterface<Placement> {};

// The detected box centre is the projected bottle centre within 2 px and the centre of the projected
// silhouette box within 1 px; the box matches the ideal mask (pixels whose centre sees the blue body); the
// depth is the front surface's; the bottle is the only thing in the mask.
//
// Geometry of the box centre: the camera looks ~10 deg down (alpha; ~15 deg at v = 300), so the box's top
// edge is the FAR rim of the top face and its bottom edge the NEAR rim of the bottom face. In the optical
// frame the top edge is h cos(alpha) + r sin(alpha) = 0.104 m above the centre and b = r cos(alpha) - h sin(alpha)
// = +0.015 m farther; the bottom edge as far below and 0.015 m nearer. The nearer bottom edge images
// farther out, so the box centre lies BELOW the projected body centre by about f * 0.104 * b / Z^2 = 1.0 px at
// 1 m, 0.25 px at 2 m (measured 1.04 px at 1 m). Horizontally an upright cylinder's silhouette is symmetric
// about its axis (the off-axis asymmetry of the tangent rays is f tan(theta) (r/Z)^2 < 0.1 px). Hence 2 px
// against the projected centre; the silhouette box computed from the rims is the exact reference (1 px).
TEST_P(ArenaPlacement, BoxCentreIsTheProjectedBottleAndDepthItsFrontSurface) {
  const Placement pl = GetParam();
  const Vector3d c = placeBottleAtPixel(pl.u, pl.v, pl.Z);
  ASSERT_NEAR(toOptical(bottlePos()).z(), pl.Z, 1e-9);
  ASSERT_GT(c.z() - kHalfHeight, 0.05);  // above the floor
  RgbdFrame f;
  render(f);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 1.25, det));
  EXPECT_TRUE(det.valid);
  EXPECT_DOUBLE_EQ(det.stamp_s, 1.25);
  EXPECT_FALSE(det.at_border);

  const Vector2d uv = projectWorld(bottlePos());
  EXPECT_NEAR(uv.x(), pl.u, 1e-6);
  EXPECT_NEAR(uv.y(), pl.v, 1e-6);
  EXPECT_NEAR(det.center_px.x(), uv.x(), 2.0);
  EXPECT_NEAR(det.center_px.y(), uv.y(), 2.0);

  const Box sil = silhouetteBox(bottlePos());
  EXPECT_NEAR(det.center_px.x(), sil.centre().x(), 1.0);
  EXPECT_NEAR(det.center_px.y(), sil.centre().y(), 1.0);

  // The ideal mask: every pixel whose centre ray sees the blue body (geometry, not the renderer).
  int iu0 = kW, iu1 = -1, iv0 = kH, iv1 = -1;
  long ideal = 0;
  for (int v = std::max(0, static_cast<int>(sil.v0) - 3); v <= std::min(kH - 1, static_cast<int>(sil.v1) + 3); ++v)
    for (int u = std::max(0, static_cast<int>(sil.u0) - 3); u <= std::min(kW - 1, static_cast<int>(sil.u1) + 3); ++u)
      if (std::isfinite(bodyVisibleDepth(u, v, bottlePos()))) {
        ++ideal;
        iu0 = std::min(iu0, u), iu1 = std::max(iu1, u), iv0 = std::min(iv0, v), iv1 = std::max(iv1, v);
      }
  std::printf("Z %.0f (%.1f, %.1f): box u %d..%d v %d..%d, ideal u %d..%d v %d..%d; area %.0f ideal %ld; "
              "centre (%.2f, %.2f) projected (%.2f, %.2f) silhouette (%.2f, %.2f); depth %.4f\n",
              pl.Z, pl.u, pl.v, det.bbox_x, det.bbox_x + det.bbox_w - 1, det.bbox_y, det.bbox_y + det.bbox_h - 1,
              iu0, iu1, iv0, iv1, det.area_px, ideal, det.center_px.x(), det.center_px.y(), uv.x(), uv.y(),
              sil.centre().x(), sil.centre().y(), det.depth_m);
  // Each box edge within a pixel of the ideal one. (Beside the cap the top face shows as slivers narrower
  // than the 3 px opening, which removes them: the top edge may come down by up to a pixel or two there.)
  EXPECT_LE(std::abs(det.bbox_x - iu0), 1);
  EXPECT_LE(std::abs(det.bbox_x + det.bbox_w - 1 - iu1), 1);
  EXPECT_LE(std::abs(det.bbox_y + det.bbox_h - 1 - iv1), 1);
  EXPECT_LE(std::abs(det.bbox_y - iv0), 2);
  EXPECT_NEAR(det.area_px, ideal, 0.05 * ideal);

  // Depth: the front surface on the ray through the detected centre (Z - r head-on). The median over the
  // blob sits a few millimetres behind it (the wall recedes towards the silhouette: the median pixel is at
  // r sqrt(3)/2 in front of the axis, 4.4 mm behind the front), well inside 2 cm.
  const double front = bodyVisibleDepth(det.center_px.x(), det.center_px.y(), bottlePos());
  ASSERT_TRUE(std::isfinite(front));
  EXPECT_NEAR(front, pl.Z - kRadius, 0.01);
  EXPECT_NEAR(det.depth_m, front, 0.02);
  EXPECT_GT(det.depth_samples, 0.9 * det.area_px);
  EXPECT_LE(det.depth_samples, det.area_px);
  EXPECT_TRUE(det.hasDepth());
  // The deprojected point is the bottle's front, i.e. its centre moved towards the camera by about r.
  const Vector3d p_true = toOptical(bottlePos());
  EXPECT_DOUBLE_EQ(det.p_optical.z(), det.depth_m);
  EXPECT_LT((det.p_optical - p_true).norm(), kRadius + 0.02);

  // Nothing else in the image is selected: the mask lies inside the silhouette box (+1 px).
  const cv::Mat& m = seg.mask();
  long outside = 0;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      if (m.at<uint8_t>(v, u) && (u < sil.u0 - 1 || u > sil.u1 + 1 || v < sil.v0 - 1 || v > sil.v1 + 1)) ++outside;
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(cv::countNonZero(m), static_cast<int>(det.area_px));
}

// On the optical axis and 0.25 of the half-width (80 px) / half-height (60 px) off it, at 1, 2 and 3 m
// (at 1 m the bottle is 126 px tall: below the centre the gripper fingers would hide it, so the low
// placements are at 2 and 3 m).
// The camera draws textured surfaces (the floor's checker) in their mean colour by default (camera.textures,
// sim::CameraScene: a third of a frame's render time on llvmpipe). No texture of the arena is blue, so the blob is
// the same one with and without them: the same box, area within 0.5% and centre within 0.1 px (pixels at the
// silhouette that mix the bottle with the floor behind it may flip), the same depth.
TEST_P(ArenaPlacement, TheFloorsTextureChangesNothingTheSegmentationSees) {
  const Placement pl = GetParam();
  placeBottleAtPixel(pl.u, pl.v, pl.Z);
  Detection det[2];
  for (int textures = 0; textures < 2; ++textures) {
    sag::sim::CameraScene scene(world_->model(), textures == 1);
    scene.update(world_->data(), cam_);
    RgbdFrame f;
    renderer_->renderCamera(scene, kW, kH, f);
    ColorSegmenter seg(SegmentationParams{}, kW, kH);
    ASSERT_TRUE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 0.0, det[textures]));
  }
  EXPECT_EQ(det[0].bbox_x, det[1].bbox_x);
  EXPECT_EQ(det[0].bbox_y, det[1].bbox_y);
  EXPECT_EQ(det[0].bbox_w, det[1].bbox_w);
  EXPECT_EQ(det[0].bbox_h, det[1].bbox_h);
  EXPECT_NEAR(det[0].area_px, det[1].area_px, 0.005 * det[1].area_px);
  EXPECT_NEAR(det[0].center_px.x(), det[1].center_px.x(), 0.1);
  EXPECT_NEAR(det[0].center_px.y(), det[1].center_px.y(), 0.1);
  EXPECT_NEAR(det[0].depth_m, det[1].depth_m, 1e-3);
}

TEST_F(Arena, WithoutTexturesTheFloorIsItsCheckersMeanColour) {
  // Looking down at the floor in front of the robot: the textured render's mean colour over a patch of many
  // checker squares is the untextured render's colour there (both lit alike), within 2 grey levels.
  setHomePose(0.0);
  world_->setStaticBodyPosition("stool", Vector3d(-4, -4, 0));
  world_->setFreeBodyPosition("bottle", Vector3d(-4, -4, 0.6));
  world_->forward();
  double mean[2][3] = {};
  for (int textures = 0; textures < 2; ++textures) {
    sag::sim::CameraScene scene(world_->model(), textures == 1);
    scene.update(world_->data(), cam_);
    RgbdFrame f;
    renderer_->renderCamera(scene, kW, kH, f);
    // The bottom third of the image sees the floor (the home pose looks ~10 deg down).
    long n = 0;
    for (int v = 2 * kH / 3; v < kH; ++v)
      for (int u = 0; u < kW; ++u, ++n)
        for (int c = 0; c < 3; ++c) mean[textures][c] += f.rgb[3 * (v * kW + u) + c];
    for (int c = 0; c < 3; ++c) mean[textures][c] /= n;
  }
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[0][c], mean[1][c], 2.0) << "channel " << c;
  EXPECT_GT(mean[1][0], 40.0);  // the floor is in view, not the black background
}

INSTANTIATE_TEST_SUITE_P(
    OneTwoThreeMetres, ArenaPlacement,
    ::testing::Values(Placement{319.5, 239.5, 1.0}, Placement{319.5, 239.5, 2.0}, Placement{319.5, 239.5, 3.0},
                      Placement{239.5, 239.5, 1.0}, Placement{399.5, 239.5, 1.0}, Placement{319.5, 179.5, 1.0},
                      Placement{239.5, 179.5, 2.0}, Placement{399.5, 299.5, 2.0}, Placement{239.5, 239.5, 3.0},
                      Placement{399.5, 179.5, 3.0}, Placement{239.5, 269.5, 3.0}));

// The bottle half out of the image: the box is clipped at the edge and flagged.
TEST_F(Arena, BottleCutByTheImageEdgeIsFlaggedAtBorder) {
  placeBottleAtPixel(8.0, 239.5, 1.0);  // centre 8 px from the left edge, 20 px half-width
  RgbdFrame f;
  render(f);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 0.0, det));
  EXPECT_TRUE(det.at_border);
  EXPECT_EQ(det.bbox_x, 0);
  const Box sil = silhouetteBox(bottlePos());
  // The inner edge is still the bottle's: the last pixel whose centre lies inside the silhouette (the
  // rendered cylinder is a polygon, a fraction of a pixel inside the true circle).
  EXPECT_NEAR(det.bbox_x + det.bbox_w - 1, sil.u1, 1.5);
  EXPECT_GT(det.center_px.x(), 8.0 + 5.0);                 // the centre is biased inwards
}

// The vertical extent of the blob's points (issue 24, a knocked-over bottle): standing, the points of the blue body
// spread uniformly over its 0.20 m (the top face adds some at the top), so 10th to 90th percentile 0.16-0.18 m;
// lying, side-on or end-on, they spread over its 0.066 m diameter at most, 0.8 of it (0.053 m) side-on. The
// perception calls it lying below half the height (0.10 m).
TEST_F(Arena, ABottleLyingDownSpreadsVerticallyLessThanHalfItsHeight) {
  const Vector3d up = camRot().transpose() * Vector3d::UnitZ();
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  sag::vision::Candidates c;
  RgbdFrame f;
  for (const double Z : {1.0, 1.5, 2.0}) {
    const Vector3d p = placeBottleAtPixel(319.5, 200.0, Z);
    render(f);
    ASSERT_EQ(seg.detectAll(f.rgb.data(), f.depth_m.data(), K_, 0.0, c, up), 1) << Z;
    EXPECT_GT(c.det[0].vertical_extent_m, 0.15) << "standing, Z " << Z;
    EXPECT_LT(c.det[0].vertical_extent_m, 0.19) << "standing, Z " << Z;
    for (const Vector3d axis : {Vector3d::UnitY(), Vector3d::UnitX()}) {  // side-on, end-on
      world_->setFreeBodyPose("bottle", p, Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis));
      world_->forward();
      render(f);
      ASSERT_EQ(seg.detectAll(f.rgb.data(), f.depth_m.data(), K_, 0.0, c, up), 1) << Z;
      EXPECT_LT(c.det[0].vertical_extent_m, 0.06) << "lying along " << axis.transpose() << ", Z " << Z;
      EXPECT_GT(c.det[0].vertical_extent_m, 0.03) << "lying along " << axis.transpose() << ", Z " << Z;
    }
  }
  ASSERT_EQ(seg.detectAll(f.rgb.data(), f.depth_m.data(), K_, 0.0, c), 1);  // without the up direction
  EXPECT_TRUE(std::isnan(c.det[0].vertical_extent_m));
}

// The robot turned away from a bottle: no detection, and the mask is empty (nothing else is blue).
TEST_F(Arena, BottleBehindTheRobotIsNotDetected) {
  world_->setStaticBodyPosition("stool", Vector3d(2.2, 0.0, 0.0));  // the stool in view instead
  placeBottle(Vector3d(-2.0, 0.0, 0.6));
  ASSERT_LT(toOptical(bottlePos()).z(), 0.0);  // behind the camera
  RgbdFrame f;
  render(f);
  // The wooden stool is really in the picture: its colour (R > G > B, warm) covers many pixels.
  long wood = 0;
  for (size_t k = 0; k < f.rgb.size(); k += 3) wood += f.rgb[k] > f.rgb[k + 1] + 20 && f.rgb[k + 1] > f.rgb[k + 2] + 20;
  EXPECT_GT(wood, 1000);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  det.valid = true;
  det.bbox_w = 7;
  EXPECT_FALSE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 3.5, det));
  EXPECT_FALSE(det.valid);
  EXPECT_EQ(det.bbox_w, 0);  // reset
  EXPECT_DOUBLE_EQ(det.stamp_s, 3.5);
  EXPECT_EQ(cv::countNonZero(seg.mask()), 0);
}

// Floor, walls, the stool and the robot's own gripper, seen in every direction, never give a pixel of the
// mask (the bottle is out of the room).
TEST_F(Arena, FloorWallsStoolAndGripperAreNeverSelected) {
  world_->setStaticBodyPosition("stool", Vector3d(1.5, 0.0, 0.0));
  placeBottle(Vector3d(0.0, 0.0, -20.0));  // far below the floor
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  RgbdFrame f;
  Detection det;
  for (int k = 0; k < 8; ++k) {
    const double yaw = k * M_PI / 4;
    SCOPED_TRACE("yaw " + std::to_string(yaw));
    setHomePose(yaw);
    render(f);
    EXPECT_FALSE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 0.0, det));
    EXPECT_EQ(cv::countNonZero(seg.mask()), 0);
  }
}

// The scenario's set-up: the bottle standing on the stool, 3 m ahead. The bottle is found, the stool under
// it is not part of the blob.
TEST_F(Arena, BottleStandingOnTheStoolIsFoundWithoutTheStool) {
  world_->setStaticBodyPosition("stool", Vector3d(3.0, 0.1, 0.0));
  placeBottle(Vector3d(3.0, 0.1, 0.60));  // seat top at 0.50 m, the body's bottom face on it
  RgbdFrame f;
  render(f);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(f.rgb.data(), f.depth_m.data(), K_, 0.0, det));
  const Vector2d uv = projectWorld(bottlePos());
  EXPECT_NEAR(det.center_px.x(), uv.x(), 2.0);
  EXPECT_NEAR(det.center_px.y(), uv.y(), 2.0);
  const Box sil = silhouetteBox(bottlePos());
  EXPECT_GE(det.bbox_x, sil.u0 - 1);
  EXPECT_LE(det.bbox_x + det.bbox_w - 1, sil.u1 + 1);
  EXPECT_GE(det.bbox_y, sil.v0 - 1);
  EXPECT_LE(det.bbox_y + det.bbox_h - 1, sil.v1 + 1);
  const double front = bodyVisibleDepth(det.center_px.x(), det.center_px.y(), bottlePos());
  EXPECT_NEAR(det.depth_m, front, 0.02);
}

// detect() on a rendered frame: the only allocations are cv::connectedComponents' own work buffers (see
// segmentation.h): measured 3 per call with OpenCV's default (TBB) threading whatever the thread count
// (2..16 tried), 1 single-threaded. A frame without the target colour stops before the labelling: 0.
TEST_F(Arena, AllocationsPerDetectAreOpenCvLabellingOnly) {
  RgbdFrame with, without;
  placeBottleAtPixel(319.5, 239.5, 2.0);
  render(with);
  placeBottle(Vector3d(-2.0, 0.0, 0.6));
  render(without);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(with.rgb.data(), with.depth_m.data(), K_, 0.0, det));  // warm-up: OpenCV's lazy tables
  ASSERT_FALSE(seg.detect(without.rgb.data(), without.depth_m.data(), K_, 0.0, det));
  constexpr int kCalls = 20;
  long with_count = 0, without_count = 0;
  {
    AllocationScope scope;
    for (int k = 0; k < kCalls; ++k) seg.detect(with.rgb.data(), with.depth_m.data(), K_, 0.0, det);
    with_count = scope.count();
  }
  EXPECT_TRUE(det.valid);
  {
    AllocationScope scope;
    for (int k = 0; k < kCalls; ++k) seg.detect(without.rgb.data(), without.depth_m.data(), K_, 0.0, det);
    without_count = scope.count();
  }
  EXPECT_FALSE(det.valid);
  std::printf("allocations per detect(): %.2f with the bottle, %.2f without (OpenCV threads %d)\n",
              static_cast<double>(with_count) / kCalls, static_cast<double>(without_count) / kCalls,
              cv::getNumThreads());
  // With OpenCV's thread pool the count depends on how it splits the work (it varies with the machine's load:
  // seen 3 per call idle, more under a parallel ctest), so only the single-threaded count below is asserted.
  EXPECT_EQ(without_count, 0);

  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  seg.detect(with.rgb.data(), with.depth_m.data(), K_, 0.0, det);
  long single = 0;
  {
    AllocationScope scope;
    for (int k = 0; k < kCalls; ++k) seg.detect(with.rgb.data(), with.depth_m.data(), K_, 0.0, det);
    single = scope.count();
  }
  cv::setNumThreads(threads);
  EXPECT_LE(single, 1 * kCalls);  // the equivalence table alone
}

// ---------------------------------------------------------------------------------------------------------
// Synthetic images: the properties a render cannot isolate.

struct Image {
  int w = kW, h = kH;
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
  Image(uint8_t grey = 128, float z = 2.0f, int width = kW, int height = kH)
      : w(width), h(height), rgb(static_cast<size_t>(width) * height * 3, grey),
        depth(static_cast<size_t>(width) * height, z) {}
  void paint(int x, int y, int bw, int bh, const uint8_t c[3]) {
    for (int v = std::max(0, y); v < std::min(h, y + bh); ++v)
      for (int u = std::max(0, x); u < std::min(w, x + bw); ++u) {
        uint8_t* p = &rgb[3 * (static_cast<size_t>(v) * w + u)];
        p[0] = c[0], p[1] = c[1], p[2] = c[2];
      }
  }
  void setDepth(int x, int y, int bw, int bh, float z) {
    for (int v = y; v < y + bh; ++v)
      for (int u = x; u < x + bw; ++u) depth[static_cast<size_t>(v) * w + u] = z;
  }
};

CameraIntrinsics syntheticK(int w = kW, int h = kH) {
  CameraIntrinsics K;
  K.width = w, K.height = h;
  K.fy = K.fx = 0.5 * h / std::tan(21.5 * M_PI / 180.0);
  K.cx = 0.5 * (w - 1), K.cy = 0.5 * (h - 1);
  return K;
}

// The selection looks each pixel's colour up in a table made from OpenCV's HSV conversion: it selects what
// cv::cvtColor and the HSV box select, for every one of the 2^24 colours (one 4096 x 4096 image holding each
// once), for the default box and for a red box whose hue wraps around 0, and for an image width that is not a
// multiple of any SIMD width (cvtColor's scalar tail).
TEST(ColorSegmenter, TheColourTableSelectsWhatOpenCvsHsvConversionSelectsForEveryColour) {
  SegmentationParams red;
  red.h_min = 170, red.h_max = 10, red.s_min = 60, red.v_min = 25, red.v_max = 250;
  for (SegmentationParams p : {SegmentationParams{}, red}) {
    p.open_px = p.close_px = 0;  // the mask is then the selection itself
    p.min_area_px = 1;
    for (int w : {4096, 4093}) {
      const int h = static_cast<int>((size_t{1} << 24) / 4096) + (w == 4093 ? 13 : 0);
      cv::Mat rgb(h, w, CV_8UC3);
      for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
        const uint32_t c = static_cast<uint32_t>(i * 2654435761u) & 0xFFFFFF;  // odd multiplier: a permutation
        rgb.data[3 * i] = c >> 16, rgb.data[3 * i + 1] = (c >> 8) & 255, rgb.data[3 * i + 2] = c & 255;
      }
      cv::Mat hsv;
      cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
      ColorSegmenter seg(p, w, h);
      Detection det;
      seg.detect(rgb.data, nullptr, syntheticK(w, h), 0.0, det);
      long selected = 0, differ = 0;
      const bool wrap = p.h_min > p.h_max;
      for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
        const int H = hsv.data[3 * i], S = hsv.data[3 * i + 1], V = hsv.data[3 * i + 2];
        const bool in = (wrap ? (H >= p.h_min || H <= p.h_max) : (H >= p.h_min && H <= p.h_max)) && S >= p.s_min &&
                        S <= p.s_max && V >= p.v_min && V <= p.v_max;
        selected += in;
        differ += in != (seg.mask().data[i] != 0);
      }
      EXPECT_EQ(differ, 0) << "box h " << p.h_min << ".." << p.h_max << ", width " << w;
      EXPECT_GT(selected, 100000);  // each box holds a good share of the colours
    }
  }
}

TEST(ColorSegmenter, ImagesWithoutTheTargetBlueGiveNoDetection) {
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  // Uniform greys, from black to white.
  for (int g : {0, 30, 90, 128, 200, 255}) {
    Image img(static_cast<uint8_t>(g));
    EXPECT_FALSE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det)) << "grey " << g;
  }
  // Large patches of the scene's other colours and of hues next to the blue band: wood, floor checker,
  // wall, the robot's yellow and dark greys, cyan (H 90), violet (H 140), green, red, desaturated blue
  // (S ~ 90: a blue-grey).
  const uint8_t colours[][3] = {{140, 92, 51},  {140, 135, 128}, {115, 112, 107}, {204, 199, 184},
                                {217, 166, 26}, {38, 38, 38},    {0, 200, 200},   {160, 40, 220},
                                {30, 200, 30},  {220, 30, 30},   {120, 130, 190}};
  Image img(128);
  for (int k = 0; k < 11; ++k) img.paint(20 + 55 * k, 100, 50, 200, colours[k]);
  EXPECT_FALSE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(cv::countNonZero(seg.mask()), 0);
  // Every field but the stamp is the default.
  EXPECT_FALSE(det.valid);
  EXPECT_EQ(det.bbox_x | det.bbox_y | det.bbox_w | det.bbox_h, 0);
  EXPECT_EQ(det.area_px, 0);
  EXPECT_FALSE(det.at_border);
  EXPECT_TRUE(std::isnan(det.depth_m));
  EXPECT_EQ(det.depth_samples, 0);
  EXPECT_TRUE(det.p_optical.array().isNaN().all());
}

TEST(ColorSegmenter, TheLargerOfTwoBlueBlobsIsChosen) {
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  for (bool larger_first : {true, false}) {
    SCOPED_TRACE(larger_first ? "larger blob first in raster order" : "smaller blob first");
    Image img(128);
    const int big_x = larger_first ? 100 : 400, small_x = larger_first ? 400 : 100;
    img.paint(big_x, 150, 40, 50, kBlue);   // 2000 px
    img.paint(small_x, 60, 30, 30, kBlue);  // 900 px, higher up (first in raster order)
    img.setDepth(big_x, 150, 40, 50, 1.5f);
    ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
    EXPECT_EQ(det.bbox_x, big_x);
    EXPECT_EQ(det.bbox_y, 150);
    EXPECT_EQ(det.bbox_w, 40);
    EXPECT_EQ(det.bbox_h, 50);
    EXPECT_EQ(det.area_px, 2000);
    EXPECT_FALSE(det.at_border);
    EXPECT_FLOAT_EQ(det.depth_m, 1.5f);
    EXPECT_EQ(det.depth_samples, 2000);  // only the chosen blob's pixels
  }
}

TEST(ColorSegmenter, BoxCentreFollowsThePixelCentreConvention) {
  // A box of w pixels from column x spans [x - 0.5, x + w - 0.5]: centre x + (w - 1)/2.
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  for (int wpx : {20, 21}) {
    Image img(128);
    img.paint(300, 200, wpx, 31, kBlue);
    ASSERT_TRUE(seg.detect(img.rgb.data(), nullptr, syntheticK(), 0.0, det));
    EXPECT_DOUBLE_EQ(det.center_px.x(), 300 + 0.5 * (wpx - 1));
    EXPECT_DOUBLE_EQ(det.center_px.y(), 215.0);
  }
  // A blob centred on the principal point has its centre there, and deprojects onto the optical axis.
  Image img(128, 1.2f);
  img.paint(310, 230, 20, 20, kBlue);  // columns 310..329: centre 319.5 = cx
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_DOUBLE_EQ(det.center_px.x(), syntheticK().cx);
  EXPECT_DOUBLE_EQ(det.center_px.y(), syntheticK().cy);
  EXPECT_NEAR(det.p_optical.x(), 0.0, 1e-12);
  EXPECT_NEAR(det.p_optical.y(), 0.0, 1e-12);
  EXPECT_NEAR(det.p_optical.z(), 1.2, 1e-6);
}

TEST(ColorSegmenter, BlobTouchingAnyImageEdgeIsAtBorder) {
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  const struct {
    int x, y;
    const char* edge;
  } cases[] = {{0, 200, "left"}, {kW - 30, 200, "right"}, {300, 0, "top"}, {300, kH - 40, "bottom"},
               {-10, -10, "corner (clipped)"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.edge);
    Image img(128);
    img.paint(c.x, c.y, 30, 40, kBlue);
    ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
    EXPECT_TRUE(det.at_border);
  }
  // Three pixels off the edges: not at the border. (Closer than close_px/2 + 1 = 3 px, the closing joins the
  // blob to the edge, as cv::morphologyEx does with its default border: outside the image counts as
  // "anything", so a gap to the edge narrower than the kernel is closed. The flag is then conservative.)
  Image img(128);
  img.paint(3, 3, 30, 40, kBlue);
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_FALSE(det.at_border);
  EXPECT_EQ(det.bbox_x, 3);
  const uint8_t grey[3] = {128, 128, 128};
  img.paint(3, 3, 30, 40, grey);
  img.paint(kW - 33, kH - 43, 30, 40, kBlue);
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_FALSE(det.at_border);
  EXPECT_EQ(det.bbox_x + det.bbox_w, kW - 3);
  EXPECT_EQ(det.bbox_y + det.bbox_h, kH - 3);
  img.paint(kW - 33, kH - 43, 30, 40, grey);
  img.paint(kW - 32, kH - 42, 30, 40, kBlue);  // 2 px gap: closed to the edge
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_TRUE(det.at_border);
}

TEST(ColorSegmenter, DepthMedianIsRobustToThirtyPercentOutliers) {
  // 70 % of the blob at 1.50 m +- 5 mm (the bottle's surface), 30 % outliers anywhere in the valid range
  // (background seen through the silhouette, a hand, a reflection); a mean would be off by decimetres.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.005f, 0.005f), outlier(0.1f, 10.0f);
  std::bernoulli_distribution is_outlier(0.30);
  Image img(128, 2.0f);
  img.paint(200, 100, 50, 80, kBlue);
  double sum = 0;
  for (int v = 100; v < 180; ++v)
    for (int u = 200; u < 250; ++u) {
      float& z = img.depth[static_cast<size_t>(v) * kW + u];
      z = is_outlier(rng) ? outlier(rng) : 1.5f + noise(rng);
      sum += z;
    }
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.depth_samples, 50 * 80);
  EXPECT_NEAR(det.depth_m, 1.5, 0.01);
  EXPECT_GT(std::abs(sum / (50 * 80) - 1.5), 0.5);  // the mean is useless here
  // All outliers on one side (everything nearer): the median still sits on the surface.
  for (int v = 100; v < 180; ++v)
    for (int u = 200; u < 250; ++u) img.depth[static_cast<size_t>(v) * kW + u] = (u - 200) < 15 ? 0.3f : 1.5f;
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_FLOAT_EQ(det.depth_m, 1.5f);
}

TEST(ColorSegmenter, DepthMedianIsTheExactMedian) {
  // Against a full sort, odd and even sample counts, smooth, clustered, duplicated and range-edge depths
  // (the median is selected through a histogram first: it must still be exact).
  std::mt19937 rng(3);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  for (int trial = 0; trial < 12; ++trial) {
    const int side = 7 + trial * 37 % 400;  // 7 x 7 (49 samples) up to ~400 x 400 (160k)
    const int bw = std::min(side + trial % 2, kW - 20), bh = std::min(side, kH - 20);
    Image img(128, 20.0f);
    img.paint(10, 10, bw, bh, kBlue);
    std::vector<float> valid;
    std::uniform_real_distribution<float> any(0.1f, 10.0f), near(1.0f, 1.01f);
    for (int v = 10; v < 10 + bh; ++v)
      for (int u = 10; u < 10 + bw; ++u) {
        float z;
        switch ((u + v + trial) % 5) {
          case 0: z = any(rng); break;
          case 1: z = near(rng); break;
          case 2: z = 1.005f; break;  // many equal values
          case 3: z = trial % 3 ? 0.1f : 10.0f; break;  // at the ends of the valid range
          default: z = 1.0f + 0.001f * static_cast<float>(u - v); break;
        }
        img.depth[static_cast<size_t>(v) * kW + u] = z;
        valid.push_back(z);
      }
    ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
    ASSERT_EQ(det.depth_samples, static_cast<int>(valid.size()));
    std::sort(valid.begin(), valid.end());
    const size_t n = valid.size();
    const double expected = n % 2 ? valid[n / 2] : 0.5 * (static_cast<double>(valid[n / 2 - 1]) + valid[n / 2]);
    EXPECT_DOUBLE_EQ(det.depth_m, expected) << "trial " << trial << ", " << n << " samples";
  }
}

TEST(ColorSegmenter, InvalidDepthPixelsAreNotSamples) {
  // NaN, 0 (no return), below depth_min, beyond depth_max (the far plane of the renderer reads ~19.6 m).
  Image img(128, 19.6f);
  img.paint(100, 100, 40, 40, kBlue);
  img.setDepth(100, 100, 40, 40, 2.25f);
  img.setDepth(100, 100, 40, 5, std::nanf(""));
  img.setDepth(100, 105, 40, 5, 0.0f);
  img.setDepth(100, 110, 40, 5, 0.05f);
  img.setDepth(100, 115, 40, 5, 19.6f);
  img.setDepth(100, 120, 40, 5, std::numeric_limits<float>::infinity());
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.depth_samples, 40 * 15);
  EXPECT_FLOAT_EQ(det.depth_m, 2.25f);
  // No valid depth at all: a colour-only detection.
  img.setDepth(100, 100, 40, 40, std::nanf(""));
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.depth_samples, 0);
  EXPECT_FALSE(det.hasDepth());
  EXPECT_TRUE(det.p_optical.array().isNaN().all());
}

TEST(ColorSegmenter, WithoutDepthTheDetectionIsColourOnly) {
  Image img(128);
  img.paint(100, 100, 40, 40, kBlue);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(img.rgb.data(), nullptr, syntheticK(), 4.0, det));
  EXPECT_TRUE(det.valid);
  EXPECT_EQ(det.area_px, 1600);
  EXPECT_EQ(det.depth_samples, 0);
  EXPECT_TRUE(std::isnan(det.depth_m));
  EXPECT_FALSE(det.hasDepth());
  EXPECT_TRUE(det.p_optical.array().isNaN().all());
  EXPECT_FALSE(seg.detect(nullptr, nullptr, syntheticK(), 4.0, det));  // no image at all
}

TEST(ColorSegmenter, SpecksAreRemovedAndSmallBlobsIgnored) {
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  // Isolated blue pixels and 2-px lines (sensor noise, aliasing): the 3 px opening removes them all.
  Image img(128);
  for (int k = 0; k < 400; ++k) img.paint((k * 37) % kW, (k * 91) % kH, 1 + k % 2, 1 + (k / 2) % 2, kBlue);
  img.paint(50, 400, 200, 2, kBlue);
  EXPECT_FALSE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(cv::countNonZero(seg.mask()), 0);
  // A 6 x 6 blob (36 px) is below min_area_px = 40; a 7 x 7 one (49 px) is a detection.
  Image six(128), seven(128);
  six.paint(300, 200, 6, 6, kBlue);
  seven.paint(300, 200, 7, 7, kBlue);
  EXPECT_FALSE(seg.detect(six.rgb.data(), six.depth.data(), syntheticK(), 0.0, det));
  ASSERT_TRUE(seg.detect(seven.rgb.data(), seven.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.area_px, 49);
}

TEST(ColorSegmenter, ClosingFillsASpecularHighlight) {
  // A white 3 x 3 highlight inside the blob and a 2-px white stripe across it (a label): closed.
  Image img(128);
  img.paint(200, 100, 40, 100, kBlue);
  const uint8_t white[3] = {250, 250, 250};
  img.paint(215, 130, 3, 3, white);
  img.paint(200, 150, 40, 2, white);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.area_px, 40 * 100);
  EXPECT_EQ(det.bbox_h, 100);
  // With the clean-up off, the stripe splits the blob and the highlight leaves a hole.
  SegmentationParams raw;
  raw.open_px = raw.close_px = 0;
  ColorSegmenter seg_raw(raw, kW, kH);
  ASSERT_TRUE(seg_raw.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.area_px, 40 * 50 - 9);
}

TEST(ColorSegmenter, ShadedAndLitBlueAreBothSelected) {
  // The material colour scaled by the lighting (V 40..255) keeps H = 114, S = 240.
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  for (double scale : {0.25, 0.5, 1.0, 1.17}) {
    const uint8_t c[3] = {static_cast<uint8_t>(std::lround(13 * scale)), static_cast<uint8_t>(std::lround(51 * scale)),
                          static_cast<uint8_t>(std::min(255L, std::lround(217 * scale)))};
    Image img(128);
    img.paint(100, 100, 30, 60, c);
    EXPECT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det)) << "scale " << scale;
  }
  // Too dark to tell (V < 40): not selected.
  const uint8_t dark[3] = {2, 8, 34};
  Image img(20);
  img.paint(100, 100, 30, 60, dark);
  EXPECT_FALSE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
}

TEST(ColorSegmenter, HueRangeMayWrapRound180) {
  SegmentationParams red;
  red.h_min = 170, red.h_max = 10;
  ColorSegmenter seg(red, kW, kH);
  Detection det;
  Image img(128);
  const uint8_t crimson[3] = {220, 20, 60};   // H ~ 174
  const uint8_t scarlet[3] = {220, 50, 20};   // H ~ 5
  img.paint(100, 100, 20, 20, crimson);
  img.paint(300, 100, 30, 30, scarlet);
  img.paint(450, 100, 60, 60, kBlue);  // larger, but not red
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  EXPECT_EQ(det.bbox_x, 300);
  EXPECT_EQ(cv::countNonZero(seg.mask()), 400 + 900);
}

// The mask is bit-identical to OpenCV's own pipeline (cvtColor, inRange, erode/dilate with a rectangular
// element and the default border) on the whole image, for several kernel sizes, blobs at the edges and
// noise; and the chosen blob is OpenCV's largest component.
TEST(ColorSegmenter, MaskAndBlobEqualOpenCvReferencePipeline) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  const int sizes[][2] = {{0, 0}, {3, 5}, {2, 4}, {5, 3}, {3, 0}, {0, 7}, {4, 6}};
  for (int trial = 0; trial < 6; ++trial) {
    const int w = trial % 2 ? 640 : 97, h = trial % 2 ? 480 : 61;
    Image img(128, 2.0f, w, h);
    for (auto& c : img.rgb) c = static_cast<uint8_t>(128 + (byte(rng) - 128) / 4);  // grey noise
    for (int k = 0; k < 25; ++k) {  // blue rectangles of every size, some off the edges, some speckle
      const int bw = 1 + byte(rng) % (w / 3), bh = 1 + byte(rng) % (h / 3);
      img.paint(byte(rng) % w - 5, byte(rng) % h - 5, bw, bh, kBlue);
    }
    for (int k = 0; k < w * h / 50; ++k) img.paint(byte(rng) * w / 256, byte(rng) * h / 256, 1, 1, kBlue);
    for (const auto& sz : sizes) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " open " + std::to_string(sz[0]) + " close " +
                   std::to_string(sz[1]));
      SegmentationParams p;
      p.open_px = sz[0], p.close_px = sz[1];
      p.min_area_px = 1;
      ColorSegmenter seg(p, w, h);
      Detection det;
      seg.detect(img.rgb.data(), img.depth.data(), syntheticK(w, h), 0.0, det);

      cv::Mat hsv, ref;
      cv::cvtColor(cv::Mat(h, w, CV_8UC3, img.rgb.data()), hsv, cv::COLOR_RGB2HSV);
      cv::inRange(hsv, cv::Scalar(p.h_min, p.s_min, p.v_min), cv::Scalar(p.h_max, p.s_max, p.v_max), ref);
      if (p.open_px > 1)
        cv::morphologyEx(ref, ref, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {p.open_px, p.open_px}));
      if (p.close_px > 1)
        cv::morphologyEx(ref, ref, cv::MORPH_CLOSE,
                         cv::getStructuringElement(cv::MORPH_RECT, {p.close_px, p.close_px}));
      cv::Mat diff;
      cv::compare(ref, seg.mask(), diff, cv::CMP_NE);
      EXPECT_EQ(cv::countNonZero(diff), 0);

      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(ref, labels, stats, centroids, 8, CV_32S);
      int best_area = 0, n_best = 0, best = -1;
      for (int l = 1; l < n; ++l) {
        const int a = stats.at<int>(l, cv::CC_STAT_AREA);
        if (a > best_area) best_area = a, n_best = 1, best = l;
        else if (a == best_area) ++n_best;
      }
      ASSERT_EQ(det.valid, best_area > 0);
      if (!det.valid) continue;
      EXPECT_EQ(det.area_px, best_area);
      if (n_best == 1) {  // unique largest: the same box
        EXPECT_EQ(det.bbox_x, stats.at<int>(best, cv::CC_STAT_LEFT));
        EXPECT_EQ(det.bbox_y, stats.at<int>(best, cv::CC_STAT_TOP));
        EXPECT_EQ(det.bbox_w, stats.at<int>(best, cv::CC_STAT_WIDTH));
        EXPECT_EQ(det.bbox_h, stats.at<int>(best, cv::CC_STAT_HEIGHT));
      }
    }
  }
}

TEST(ColorSegmenter, ADetectionIsResetWhenTheObjectDisappears) {
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  Image with(128, 1.0f), without(128, 1.0f);
  with.paint(100, 100, 40, 40, kBlue);
  ASSERT_TRUE(seg.detect(with.rgb.data(), with.depth.data(), syntheticK(), 1.0, det));
  EXPECT_FALSE(seg.detect(without.rgb.data(), without.depth.data(), syntheticK(), 2.0, det));
  EXPECT_DOUBLE_EQ(det.stamp_s, 2.0);
  EXPECT_EQ(det.area_px, 0);
  EXPECT_EQ(det.bbox_w, 0);
  EXPECT_TRUE(std::isnan(det.depth_m));
  EXPECT_EQ(cv::countNonZero(seg.mask()), 0);
}

TEST(ColorSegmenter, RejectsInvalidParameters) {
  auto make = [](auto edit, int w = kW, int h = kH) {
    SegmentationParams p;
    edit(p);
    ColorSegmenter seg(p, w, h);
  };
  EXPECT_THROW(make([](SegmentationParams&) {}, 0, 480), std::invalid_argument);
  EXPECT_THROW(make([](SegmentationParams& p) { p.h_max = 181; }), std::invalid_argument);
  EXPECT_THROW(make([](SegmentationParams& p) { p.s_min = -1; }), std::invalid_argument);
  EXPECT_THROW(make([](SegmentationParams& p) { p.v_min = 200, p.v_max = 100; }), std::invalid_argument);
  EXPECT_THROW(make([](SegmentationParams& p) { p.open_px = -3; }), std::invalid_argument);
  EXPECT_THROW(make([](SegmentationParams& p) { p.depth_min_m = 5, p.depth_max_m = 1; }), std::invalid_argument);
  EXPECT_NO_THROW(make([](SegmentationParams& p) { p.h_min = 170, p.h_max = 10; }));  // wrapping hue
}

TEST(DrawDetection, DrawsTheBoxAndCentreCrossOnly) {
  Image img(128);
  img.paint(200, 100, 41, 61, kBlue);
  ColorSegmenter seg(SegmentationParams{}, kW, kH);
  Detection det;
  ASSERT_TRUE(seg.detect(img.rgb.data(), img.depth.data(), syntheticK(), 0.0, det));
  std::vector<uint8_t> out = img.rgb;
  sag::vision::drawDetection(out.data(), kW, kH, det);
  auto px = [&](int u, int v) { return &out[3 * (static_cast<size_t>(v) * kW + u)]; };
  auto yellow = [&](int u, int v) { return px(u, v)[0] == 255 && px(u, v)[1] == 255 && px(u, v)[2] == 0; };
  EXPECT_TRUE(yellow(200, 100));  // box corners
  EXPECT_TRUE(yellow(240, 160));
  EXPECT_TRUE(yellow(220, 100));  // top edge
  EXPECT_TRUE(yellow(220, 130));  // the centre (220, 130)
  EXPECT_TRUE(yellow(215, 130));
  EXPECT_TRUE(yellow(220, 125));
  long changed = 0;
  for (size_t k = 0; k < out.size(); ++k) changed += out[k] != img.rgb[k];
  EXPECT_GT(changed, 0);
  long outside = 0;  // nothing drawn outside the box
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const bool out_of_box = u < 200 || u > 240 || v < 100 || v > 160;
      const size_t k = 3 * (static_cast<size_t>(v) * kW + u);
      outside += out_of_box && (out[k] != img.rgb[k] || out[k + 1] != img.rgb[k + 1] || out[k + 2] != img.rgb[k + 2]);
    }
  EXPECT_EQ(outside, 0);
  // An invalid detection draws nothing.
  std::vector<uint8_t> same = img.rgb;
  sag::vision::drawDetection(same.data(), kW, kH, Detection{});
  EXPECT_EQ(same, img.rgb);
}

}  // namespace
