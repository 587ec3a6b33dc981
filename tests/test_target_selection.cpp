// The target among the blobs of its colour (vision/perception.h, target selection; issue 11's distractor) and
// the frame timing of the perception (missing frames), on synthetic RGB-D frames: flat blue rectangles at known
// depths seen by a level camera looking along the world x axis. A bottle (radius 0.033 m, 0.20 m tall) at axis
// depth Z is 2 r f / Z pixels wide; the blue crate of the arena (0.25 m) is about four bottles wide.
#include "robot/vision/perception.h"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "support/alloc_counter.h"

namespace {

using namespace sag::vision;
using Eigen::Vector3d;

constexpr int kW = 320, kH = 240;
constexpr double kF = 300.0;        // focal length [px]
constexpr double kR = 0.033;        // the bottle's radius [m]
constexpr double kHeight = 0.20;    // its height [m]
constexpr double kCrate = 0.25;     // the distractor crate's side [m]
constexpr double kPeriod = 1.0 / 30.0;
constexpr uint8_t kBlue[3] = {13, 51, 217};  // the bottle's material, 8-bit RGB

CameraIntrinsics intrinsics() {
  CameraIntrinsics K;
  K.width = kW;
  K.height = kH;
  K.fx = K.fy = kF;
  K.cx = 0.5 * (kW - 1);
  K.cy = 0.5 * (kH - 1);
  return K;
}

// A grey frame (no blue), depth 0 (invalid) everywhere, camera at 1 m height looking along world +x, level.
struct Frame {
  std::vector<uint8_t> rgb = std::vector<uint8_t>(kW * kH * 3, 128);
  std::vector<float> depth = std::vector<float>(kW * kH, 0.0f);
  double stamp_s = 0;
  bool rolled = false;  // the camera rolled by 90 deg about its optical axis: image right is world down
  CameraImage image() const {
    CameraImage f;
    f.stamp_s = stamp_s;
    f.rgb = rgb.data();
    f.depth_m = depth.data();
    f.cam_pos = Vector3d(0, 0, 1.0);
    // world <- optical: optical z along world x, optical x along world -y, optical y along world -z (rolled:
    // optical x along world -z, optical y along world +y).
    if (rolled)
      f.cam_rot << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    else
      f.cam_rot << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    return f;
  }
  // A blue rectangle w x h [px] centred at pixel (u, v), its pixels at z-depth z [m].
  void blob(double u, double v, int w, int h, double z) {
    const int u0 = static_cast<int>(std::lround(u - 0.5 * (w - 1))), v0 = static_cast<int>(std::lround(v - 0.5 * (h - 1)));
    for (int y = std::max(0, v0); y < std::min(kH, v0 + h); ++y) {
      for (int x = std::max(0, u0); x < std::min(kW, u0 + w); ++x) {
        for (int c = 0; c < 3; ++c) rgb[3 * (y * kW + x) + c] = kBlue[c];
        depth[y * kW + x] = static_cast<float>(z);
      }
    }
  }
  // An upright object of width `width` [m] and height `height` [m] whose axis stands at world (x, y), its
  // centre at 1 m (the camera's height): its front surface at x - sqrt(3)/2 of its half width (the median
  // depth of a cylinder; the same for the tests' crate).
  void object(double x, double y, double width, double height) {
    const double z_axis = x, z_front = x - 0.5 * std::sqrt(3.0) * 0.5 * width;
    blob(0.5 * (kW - 1) - kF * y / z_axis, 0.5 * (kH - 1), static_cast<int>(std::lround(kF * width / z_axis)),
         static_cast<int>(std::lround(kF * height / z_axis)), z_front);
  }
  // A grey surface (not the target's colour) over the rows v0 .. v0 + h - 1, at z-depth z [m].
  void surface(int v0, int h, double z) {
    for (int y = std::max(0, v0); y < std::min(kH, v0 + h); ++y)
      for (int x = 0; x < kW; ++x) depth[y * kW + x] = static_cast<float>(z);
  }
  void bottle(double x, double y) { object(x, y, 2 * kR, kHeight); }
  void crate(double x, double y) { object(x, y, kCrate, kCrate); }
};

PerceptionParams params() {
  PerceptionParams p;
  p.K = intrinsics();
  p.width = kW;
  p.height = kH;
  p.object_radius_m = kR;
  p.object_height_m = kHeight;
  return p;
}

// The object's position from the frame, as onFrame computes it: the axis at (x, y, 1).
void expectAt(const PerceptionOut& o, double x, double y) {
  ASSERT_TRUE(o.seen);
  EXPECT_NEAR(o.object_world.x(), x, 0.03);
  EXPECT_NEAR(o.object_world.y(), y, 0.03);
}

}  // namespace

// The bottle at 2 m and the crate at 2.5 m in one frame: the crate is the larger blob (what the colour
// segmentation alone returns), the bottle the one of the target's size.
TEST(TargetSelection, TheBottleIsChosenOverALargerBlueCrateBySize) {
  Frame fr;
  fr.bottle(2.0, 0.3);
  fr.crate(2.5, -0.4);
  ColorSegmenter seg(params().segmentation, kW, kH);
  Detection largest;
  ASSERT_TRUE(seg.detect(fr.rgb.data(), fr.depth.data(), intrinsics(), 0.0, largest));
  EXPECT_GT(largest.center_px.x(), 0.5 * kW);  // the crate, on the right (world -y)

  Perception per(params());
  const PerceptionOut& o = per.onFrame(fr.image());
  EXPECT_EQ(o.candidates, 2);
  EXPECT_EQ(o.candidates_sized, 1);
  EXPECT_EQ(o.selection, TargetSelection::Chosen);
  ASSERT_TRUE(o.det.valid);
  EXPECT_LT(o.det.center_px.x(), 0.5 * kW);  // the bottle, on the left
  EXPECT_NEAR(o.det.size_ratio, 1.0, 0.1);
  expectAt(o, 2.0, 0.3);
}

// A crate alone is not the bottle: no detection, and the frame says why.
TEST(TargetSelection, ACrateAloneIsRejectedAsTheWrongSize) {
  Frame fr;
  fr.crate(2.5, 0.0);
  Perception per(params());
  const PerceptionOut& o = per.onFrame(fr.image());
  EXPECT_EQ(o.selection, TargetSelection::WrongSize);
  EXPECT_TRUE(rejected(o.selection));
  EXPECT_FALSE(o.det.valid);
  EXPECT_FALSE(o.seen);
  EXPECT_FALSE(o.everSeen());
}

// The crate seen through a slit: its top behind the robot's own trunk (the arena's failure mode, issue 11) is a
// strip as low as a bottle is wide, so the smaller box side passes, but six bottle widths long. The extent
// check (the box against the bottle's projected silhouette along each image axis) rejects it; without the
// target's height it would be taken.
TEST(TargetSelection, ACrateSeenThroughASlitIsRejectedByItsExtent) {
  const double z_front = 2.5 - 0.5 * std::sqrt(3.0) * kR;
  const int w_bottle = static_cast<int>(std::lround(kF * 2 * kR / 2.5));  // 8 px
  Frame strip;
  strip.blob(0.5 * (kW - 1), 0.5 * (kH - 1), static_cast<int>(std::lround(kF * kCrate / 2.5)),
             static_cast<int>(std::lround(1.5 * w_bottle)), z_front);  // 30 x 12 px
  Perception per(params());
  const PerceptionOut& o = per.onFrame(strip.image());
  EXPECT_EQ(o.selection, TargetSelection::WrongSize);
  EXPECT_FALSE(o.det.valid);
  EXPECT_FALSE(o.everSeen());

  PerceptionParams no_height = params();
  no_height.object_height_m = 0;
  Perception lax(no_height);
  EXPECT_EQ(lax.onFrame(strip.image()).selection, TargetSelection::Single);
  EXPECT_TRUE(std::isnan(lax.out().det.extent_ratio));
}

// The silhouette is projected with the camera's pose: with the camera rolled by 90 deg the upright bottle lies
// across the image (as wide as it is tall), and it is still the target; the same box with a level camera is a
// bottle lying down, two and a half of its silhouettes wide: rejected.
TEST(TargetSelection, TheExtentCheckFollowsTheCameraRoll) {
  const double z_axis = 2.0, z_front = z_axis - 0.5 * std::sqrt(3.0) * kR;
  const int along = static_cast<int>(std::lround(kF * kHeight / z_axis));   // 30 px
  const int across = static_cast<int>(std::lround(kF * 2 * kR / z_axis));  // 10 px
  Frame fr;
  fr.rolled = true;
  fr.blob(0.5 * (kW - 1), 0.5 * (kH - 1), along, across, z_front);
  Perception per(params());
  const PerceptionOut& o = per.onFrame(fr.image());
  EXPECT_EQ(o.selection, TargetSelection::Single);
  // The box's sides against the silhouette's (plus a pixel): 30 / 31 and 10 / 11.
  EXPECT_NEAR(o.det.extent_ratio, 30.0 / 31.0, 0.05);
  expectAt(o, z_axis, 0.0);

  fr.rolled = false;
  Perception level(params());
  EXPECT_EQ(level.onFrame(fr.image()).selection, TargetSelection::WrongSize);
}

// The extent is checked at first sight only: the target followed from one frame to the next may tip over (a
// bottle in flight), and is kept apart from other objects by the position gate. The bottle lying across the
// view (0.20 x 0.066 m, three upright silhouettes wide) right after an upright sighting at the same place is
// still the target; the same box at first sight is not. (Tipped part of the way, its box is squarer and the
// smaller-side check bounds it as before: it passes 2x only past a 20 deg tilt.)
TEST(TargetSelection, ATargetBeingFollowedMayTipOver) {
  const double z_axis = 2.0, z_front = z_axis - 0.5 * std::sqrt(3.0) * kR;
  Frame upright, lying;
  upright.bottle(z_axis, 0.0);
  lying.stamp_s = kPeriod;
  lying.blob(0.5 * (kW - 1), 0.5 * (kH - 1), static_cast<int>(std::lround(kF * kHeight / z_axis)),
             static_cast<int>(std::lround(kF * 2 * kR / z_axis)), z_front);
  Perception per(params());
  ASSERT_EQ(per.onFrame(upright.image()).selection, TargetSelection::Single);
  const PerceptionOut& o = per.onFrame(lying.image());
  EXPECT_EQ(o.selection, TargetSelection::Single);
  EXPECT_GT(o.det.extent_ratio, 2.0);
  expectAt(o, z_axis, 0.0);

  Perception fresh(params());
  EXPECT_EQ(fresh.onFrame(lying.image()).selection, TargetSelection::WrongSize);
}

// Part of an object seen over a nearer surface (the crate's top over the robot's own trunk) has no size to go
// by: a blob of a bottle's width whose lower side borders a surface 1 m nearer is `occluded`, and at first
// sight not taken; right after a sighting of the bottle there, it is the bottle going behind the trunk. A
// surface touching the blob (a stool's seat 5 cm nearer) is not an occluder, nor are two noisy depth pixels.
TEST(TargetSelection, ABlobHiddenInPartByANearerSurfaceIsTakenOnlyToContinueASighting) {
  const double z_axis = 2.0, z_front = z_axis - 0.5 * std::sqrt(3.0) * kR;
  const int w = static_cast<int>(std::lround(kF * 2 * kR / z_axis));  // 10 px: a bottle's width
  const int v0 = 100, h = 16;  // rows 100 .. 115: the visible top 0.11 m
  auto peek = [&](double surface_z) {
    Frame fr;
    fr.blob(0.5 * (kW - 1), v0 + 0.5 * (h - 1), w, h, z_front);
    fr.surface(v0 + h, kH - v0 - h, surface_z);  // from the first row under the blob down
    return fr;
  };
  Frame over_trunk = peek(1.0), on_seat = peek(z_front - 0.05);
  // Two outliers of the depth noise 1 m nearer under the blob on the seat: fewer than 3 probes, no occluder.
  for (const int u : {kW / 2 - 2, kW / 2 + 1}) on_seat.depth[(v0 + h + 2) * kW + u] = 1.0f;
  Perception per(params());
  const PerceptionOut& o = per.onFrame(over_trunk.image());
  EXPECT_EQ(o.candidates, 1);
  EXPECT_EQ(o.selection, TargetSelection::Partial);
  EXPECT_FALSE(o.det.valid);

  Perception seat(params());
  const PerceptionOut& os = seat.onFrame(on_seat.image());
  EXPECT_EQ(os.selection, TargetSelection::Single);
  EXPECT_FALSE(os.det.occluded);

  Frame full;
  full.bottle(z_axis, 0.0);
  ASSERT_EQ(per.onFrame(full.image()).selection, TargetSelection::Single);
  over_trunk.stamp_s = kPeriod;
  const PerceptionOut& o2 = per.onFrame(over_trunk.image());
  EXPECT_TRUE(o2.det.occluded);
  EXPECT_EQ(o2.selection, TargetSelection::Single);

  PerceptionParams unchecked = params();
  unchecked.segmentation.occluder_margin_m = 0;
  Perception lax(unchecked);
  EXPECT_EQ(lax.onFrame(over_trunk.image()).selection, TargetSelection::Single);
}

// Two bottles of the same size 1 m apart: at first sight nothing tells which is the target (ambiguous, none
// taken); once one was seen alone, the one near that sighting is the target.
TEST(TargetSelection, TwoBottlesAreAmbiguousAtFirstSightThenToldApartByPosition) {
  Perception per(params());
  Frame both;
  both.bottle(2.0, 0.5);
  both.bottle(2.0, -0.5);
  const PerceptionOut& o0 = per.onFrame(both.image());
  EXPECT_EQ(o0.selection, TargetSelection::Ambiguous);
  EXPECT_EQ(o0.candidates, 2);
  EXPECT_EQ(o0.candidates_sized, 2);
  EXPECT_FALSE(o0.det.valid);
  EXPECT_FALSE(o0.seen);

  Frame alone;
  alone.stamp_s = kPeriod;
  alone.bottle(2.0, -0.5);
  const PerceptionOut& o1 = per.onFrame(alone.image());
  EXPECT_EQ(o1.selection, TargetSelection::Single);
  expectAt(o1, 2.0, -0.5);

  // Both again, the target moved by 5 cm: the one near where it was last seen (0.3 m gate).
  Frame again;
  again.stamp_s = 2 * kPeriod;
  again.bottle(2.0, 0.5);
  again.bottle(2.05, -0.5);
  const PerceptionOut& o2 = per.onFrame(again.image());
  EXPECT_EQ(o2.selection, TargetSelection::Chosen);
  EXPECT_EQ(o2.candidates_sized, 1);  // the other one is outside the gate
  expectAt(o2, 2.05, -0.5);
}

// A bottle of the target's size, 1.5 m from where the target was last seen 0.1 s before, is not taken: outside
// the 0.3 m + 2 m/s x 0.1 s gate. The gate grows with the time since the sighting: 0.6 s later (0.3 + 2 x 0.7 m
// = 1.7 m) it is the target.
TEST(TargetSelection, ABottleFarFromTheLastSightingIsTakenOnlyOnceTheGateHasGrown) {
  Perception per(params());
  Frame a;
  a.bottle(2.0, 0.75);
  per.onFrame(a.image());
  ASSERT_TRUE(per.out().seen);
  Frame b;
  b.stamp_s = 0.1;
  b.bottle(2.0, -0.75);
  EXPECT_EQ(per.onFrame(b.image()).selection, TargetSelection::OutsideGate);
  EXPECT_FALSE(per.out().seen);
  b.stamp_s = 0.7;
  EXPECT_EQ(per.onFrame(b.image()).selection, TargetSelection::Single);
  expectAt(per.out(), 2.0, -0.75);
}

// A finger across the bottle splits it in two blobs whose centres are 0.16 m apart: parts of one object
// (same_object_m = 0.2 m), the larger is taken; the frame is not ambiguous.
TEST(TargetSelection, PartsOfOneBottleAreOneObject) {
  Frame fr;
  const double u = 0.5 * (kW - 1), z_axis = 2.0, z = z_axis - 0.5 * std::sqrt(3.0) * kR;
  const int w = static_cast<int>(std::lround(kF * 2 * kR / z_axis));
  fr.blob(u, 100, w, 14, z);  // the top part; a 7 px gap (the finger, wider than the closing's 5 px)
  fr.blob(u, 124, w, 20, z);  // the bottom part, larger: 24 px lower, 0.16 m at 2 m
  Perception per(params());
  const PerceptionOut& o = per.onFrame(fr.image());
  EXPECT_EQ(o.candidates, 2);
  EXPECT_EQ(o.selection, TargetSelection::Chosen);
  ASSERT_TRUE(o.det.valid);
  EXPECT_EQ(o.det.bbox_h, 20);
}

// Frames at 30 Hz from the 1 kHz tick, with a gap of 4 frames: the perception counts the frame periods without a
// frame (a frame is missing (k + 0.5) periods after the last one) and the gap; a frame without the object is a
// frame, not a missing one.
TEST(TargetSelection, MissingFramesAreCountedFromTheGapsInTheStream) {
  Perception per(params());
  Frame empty, with;
  with.bottle(2.0, 0.0);
  int delivered = 0;
  for (int tick = 0; tick <= 1000; ++tick) {
    const double t = 1e-3 * tick;
    per.beginTick(t);
    const int k = static_cast<int>(std::lround(t / kPeriod));
    const bool due = std::fabs(t - k * kPeriod) < 0.5e-3;
    if (due && !(k >= 10 && k < 14)) {  // frames 10..13 never come
      Frame& f = k % 2 ? with : empty;
      f.stamp_s = t - kPeriod;
      per.onFrame(f.image());
      ++delivered;
    }
    if (tick == 400) {  // 0.1 s = 3 periods after frame 9 (0.3 s): 2 missing (past 1.5 and 2.5 periods)
      EXPECT_EQ(per.out().frames_missing, 2);
      EXPECT_NEAR(per.out().frame_age_s, 0.1, 1e-9);
    }
  }
  const PerceptionOut& o = per.out();
  EXPECT_EQ(o.frames, delivered);
  EXPECT_EQ(o.frames_missing_total, 4);
  EXPECT_EQ(o.late_gaps, 1);
  EXPECT_NEAR(o.max_gap_s, 5 * kPeriod, 1.5e-3);
  EXPECT_EQ(o.frames_missing, 0);
}

// Choosing among several blobs allocates nothing beyond the segmentation's labelling (one OpenCV table per frame
// with blobs, single-threaded OpenCV as in the runner).
TEST(TargetSelection, AFrameWithSeveralBlobsAllocatesOnlyTheLabelling) {
  cv::setNumThreads(1);
  Perception per(params());
  Frame fr;
  fr.bottle(2.0, 0.3);
  fr.bottle(2.0, -0.4);
  fr.crate(3.0, 0.0);
  per.onFrame(fr.image());  // warm-up
  AllocationScope scope;
  for (int k = 1; k <= 10; ++k) {
    fr.stamp_s = k * kPeriod;
    per.beginTick(fr.stamp_s);
    per.onFrame(fr.image());
  }
  EXPECT_LE(scope.count(), 10);
}

// A blob cut by the image border on one image axis keeps its extent along the other: at first sight it is taken
// when that extent is the target's (a bottle half out of view: its whole height), and not otherwise (the edge of
// something taller or shorter); right after a sighting, near where the target is expected, it is the target
// leaving the view whatever its size.
TEST(TargetSelection, ABlobCutByTheBorderIsTakenOnlyToContinueASighting) {
  Perception per(params());
  Frame sliver;
  sliver.blob(2, 0.5 * (kH - 1), 5, 60, 2.0);  // 5 px at the left edge, 2 m away, twice a bottle's height
  EXPECT_EQ(per.onFrame(sliver.image()).selection, TargetSelection::Partial);
  EXPECT_FALSE(per.out().det.valid);

  Frame full, cut;
  full.stamp_s = kPeriod;
  full.bottle(2.0, 1.0);  // near the left edge (u = 9.5 px), in full view
  ASSERT_EQ(per.onFrame(full.image()).selection, TargetSelection::Single);
  cut.stamp_s = 2 * kPeriod;
  cut.bottle(2.0, 1.05);  // 5 cm further left: cut by the edge
  const PerceptionOut& o = per.onFrame(cut.image());
  ASSERT_TRUE(o.det.at_border);
  EXPECT_EQ(o.selection, TargetSelection::Single);
  EXPECT_TRUE(o.seen);
}

// Issue 24: a bottle half in view at the start (cut by the left border, or by the top one) is taken at first
// sight by its uncut extent, and its 3-D position is that of the part in view (the servo brings the rest in).
TEST(TargetSelection, ABottleHalfOutOfViewIsTakenByItsUncutExtent) {
  const int h = static_cast<int>(std::lround(kF * kHeight / 2.0));  // 30 px at 2 m
  Frame left;
  left.bottle(2.0, 1.08);  // the axis at u = -2.5 px: 7 of its 10 px columns out of view
  Perception a(params());
  const PerceptionOut& o = a.onFrame(left.image());
  ASSERT_TRUE(o.det.at_border);
  EXPECT_EQ(o.det.bbox_h, h);
  EXPECT_LT(o.det.bbox_w, 5);
  EXPECT_EQ(o.selection, TargetSelection::Single);
  EXPECT_TRUE(o.seen);

  Frame top;  // a bottle 10 px wide at 2 m whose top half lies above the image
  const double z_front = 2.0 - 0.5 * std::sqrt(3.0) * kR;
  top.blob(0.5 * (kW - 1), 7.0, 10, 15, z_front);
  Perception b(params());
  EXPECT_EQ(b.onFrame(top.image()).selection, TargetSelection::Single);
  EXPECT_TRUE(b.out().seen);

  PerceptionParams never = params();
  never.select.partial_extent_tol = -1;  // the rule off: as before issue 24
  Perception c(never);
  EXPECT_EQ(c.onFrame(left.image()).selection, TargetSelection::Partial);
}

// What a bottle half in view must not let in: the arena's crate cut by the border is 1.5-1.65 times a bottle's
// height at its depth (measured in the arena: its front and top faces), a blob cut on both axes (an image corner)
// has no extent to go by, and a blob cut by a nearer surface is never taken at first sight.
TEST(TargetSelection, ACrateCutByTheBorderOrACornerBlobIsNotTakenAtFirstSight) {
  const double z_front = 2.0 - 0.5 * std::sqrt(3.0) * kR;
  const int h = static_cast<int>(std::lround(kF * kHeight / 2.0));
  Frame crate;  // the crate's strip at the left border, 1.5 bottle heights tall, 2 bottle widths wide
  crate.blob(9.5, 0.5 * (kH - 1), 20, static_cast<int>(std::lround(1.5 * h)), z_front);
  Perception a(params());
  EXPECT_EQ(a.onFrame(crate.image()).selection, TargetSelection::Partial);
  EXPECT_FALSE(a.out().det.valid);

  Frame corner;  // a bottle's size, in the top-left corner: cut on both axes
  corner.blob(3.0, 7.0, 8, 15, z_front);
  Perception b(params());
  EXPECT_EQ(b.onFrame(corner.image()).selection, TargetSelection::Partial);

  Frame hidden;  // a bottle's height at the left border, its right side behind a nearer surface
  hidden.blob(3.0, 0.5 * (kH - 1), 8, h, z_front);
  for (int y = 0; y < kH; ++y)
    for (int x = 8; x < 20; ++x) hidden.depth[y * kW + x] = 1.0f;
  Perception c(params());
  const PerceptionOut& o = c.onFrame(hidden.image());
  ASSERT_TRUE(o.candidates == 1);
  EXPECT_EQ(o.selection, TargetSelection::Partial);
}

// Issue 24: the target seen whole lying on its side (its points spread vertically less than half its height) at one
// place, frame after frame, is counted (lying_streak, for the SAG's ObjectUpright); a view of it standing resets the
// count, and so does one 0.3 m away (a bottle tumbling through the air is not lying anywhere).
TEST(TargetSelection, ATargetLyingOnItsSideIsCountedFrameAfterFrameAtOnePlace) {
  const double z_front = 2.0 - 0.5 * std::sqrt(3.0) * kR;
  const int along = static_cast<int>(std::lround(kF * kHeight / 2.0));   // 30 px
  const int across = static_cast<int>(std::lround(kF * 2 * kR / 2.0));  // 10 px
  Perception per(params());
  int k = 0;
  auto frame = [&](double u, int w, int h) -> const PerceptionOut& {
    Frame f;
    f.stamp_s = k++ * kPeriod;
    f.blob(u, 0.5 * (kH - 1), w, h, z_front);
    return per.onFrame(f.image());
  };
  const double u0 = 0.5 * (kW - 1);
  ASSERT_TRUE(frame(u0, across, along).seen);  // standing: taken
  EXPECT_FALSE(per.out().lying);
  EXPECT_EQ(per.out().lying_streak, 0);
  for (int i = 1; i <= 10; ++i) {  // knocked over where it stood: 30 px wide, 10 px tall
    const PerceptionOut& o = frame(u0, along, across);
    ASSERT_TRUE(o.seen) << i;
    EXPECT_TRUE(o.lying) << i;
    EXPECT_EQ(o.lying_streak, i);
  }
  EXPECT_NEAR(per.out().lying_at.y(), 0.0, 0.03);
  EXPECT_EQ(frame(u0 - kF * 0.3 / 2.0, along, across).lying_streak, 1);  // 0.3 m to the right: a new place
  EXPECT_EQ(frame(u0 - kF * 0.3 / 2.0, across, along).lying_streak, 0);  // standing again
  EXPECT_FALSE(per.out().lying);
}
