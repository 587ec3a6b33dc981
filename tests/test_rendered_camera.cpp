// The camera rendered off the physics thread (sim/rendered_camera.h): the same frames, at the same simulated
// times, whatever the number of render threads (0: rendered at capture on the caller's thread, the reference),
// and the same as the one-step CameraSensor::capture of a frame rendered in place.
#include "sim/rendered_camera.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "support/scratch.h"

namespace {

using sag::sim::CameraFrame;
using sag::sim::CameraSensor;
using sag::sim::CameraSensorParams;
using sag::sim::RenderedCamera;

// A red ball on a slide joint swinging across the view of a fixed camera, 2 m in front of a grey wall: every
// frame differs from the one before, and depth has edges for the noise and the holes to act on.
constexpr const char* kScene = R"(<mujoco>
  <statistic extent="5" center="2 0 1"/>
  <visual><map znear="0.01" zfar="20"/><quality shadowsize="0"/><global offwidth="640" offheight="480"/></visual>
  <worldbody>
    <camera name="eye" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="43"/>
    <body name="ball" pos="2 0 1"><joint name="swing" type="slide" axis="0 1 0"/>
      <geom type="sphere" size="0.1" rgba="0.9 0.1 0.1 1"/></body>
    <geom name="wall" type="box" pos="4.0 0 1" size="0.01 12 8" rgba="0.6 0.6 0.6 1"/>
  </worldbody>
</mujoco>)";

struct Delivery {
  long number = 0;
  double stamp_s = 0, t_s = 0;
  size_t rgb_hash = 0, depth_hash = 0;
  bool operator==(const Delivery& o) const {
    return number == o.number && stamp_s == o.stamp_s && t_s == o.t_s && rgb_hash == o.rgb_hash &&
           depth_hash == o.depth_hash;
  }
};

size_t hashBytes(const void* p, size_t n) {
  return std::hash<std::string_view>{}(std::string_view(static_cast<const char*>(p), n));
}

Delivery record(const CameraFrame& f, double t) {
  return {f.number, f.stamp_s, t, hashBytes(f.image.rgb.data(), f.image.rgb.size()),
          hashBytes(f.image.depth_m.data(), f.image.depth_m.size() * sizeof(float))};
}

struct Scene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int cam = -1;
  Scene() {
    const std::string path = sag::test::scratchPath("swinging_ball.xml");
    std::ofstream(path) << kScene;
    char err[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
    if (!m) {
      ADD_FAILURE() << err;
      return;
    }
    d = mj_makeData(m);
    cam = mj_name2id(m, mjOBJ_CAMERA, "eye");
  }
  ~Scene() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  void at(double t) {  // the ball's state at t: 0.6 m peak to peak at 0.7 Hz
    d->qpos[0] = 0.3 * std::sin(2 * M_PI * 0.7 * t);
    mj_forward(m, d);
  }
};

CameraSensorParams noisy() {
  CameraSensorParams p;
  p.noise_scale = 2.0;
  p.drop_probability = 0.2;
  p.fault_drop_probability = 0.1;
  p.fault_latency_s = 0.05;
  p.hole_fraction = 0.1;
  p.hole_radius_px = 2;
  p.seed = 7;
  return p;
}

struct CameraRun {
  std::vector<Delivery> frames;
  long captured = 0, dropped = 0, delivered = 0, overwritten = 0;
  size_t rendered = 0;
};

// 1 kHz ticks for duration_s, as the runner does them: deliver, then capture when due.
CameraRun runCamera(int threads, const CameraSensorParams& p, double duration_s = 1.0) {
  Scene s;
  CameraRun r;
  if (!s.m) return r;
  RenderedCamera cam(s.m, s.cam, 320, 240, threads, p);
  for (long k = 0; k <= std::lround(duration_s * 1000); ++k) {
    const double t = k * 1e-3;
    s.at(t);
    if (const CameraFrame* f = cam.deliver(t)) r.frames.push_back(record(*f, t));
    if (cam.due(t)) cam.capture(s.d, t);
  }
  r.captured = cam.sensor().captured();
  r.dropped = cam.sensor().dropped();
  r.delivered = cam.sensor().delivered();
  r.overwritten = cam.sensor().overwritten();
  r.rendered = cam.renderMs().size();
  return r;
}

TEST(RenderedCamera, OneOrTwoRenderThreadsGiveTheFramesOfRenderingInPlace) {
  const CameraRun ref = runCamera(0, noisy());
  ASSERT_GT(ref.frames.size(), 15u);  // 30 Hz for 1 s, less about 28% dropped
  // The ball moves: consecutive frames differ (so equal hashes below are no accident of a still image).
  for (size_t i = 1; i < ref.frames.size(); ++i) EXPECT_NE(ref.frames[i].rgb_hash, ref.frames[i - 1].rgb_hash);
  for (int threads : {1, 2}) {
    const CameraRun r = runCamera(threads, noisy());
    ASSERT_EQ(r.frames.size(), ref.frames.size()) << threads << " threads";
    for (size_t i = 0; i < r.frames.size(); ++i) EXPECT_TRUE(r.frames[i] == ref.frames[i]) << threads << " threads, frame " << i;
    EXPECT_EQ(r.dropped, ref.dropped);
  }
}

TEST(RenderedCamera, EachFrameArrivesAtItsCaptureTimePlusTheLatencyNotBefore) {
  const CameraSensorParams p = noisy();
  const CameraRun r = runCamera(2, p);
  ASSERT_FALSE(r.frames.empty());
  for (const Delivery& f : r.frames) {
    EXPECT_GE(f.t_s + 1e-9, f.stamp_s + p.totalLatency());
    EXPECT_LT(f.t_s, f.stamp_s + p.totalLatency() + 1e-3 + 1e-9);  // the first tick at or after it
  }
}

TEST(RenderedCamera, DroppedFramesAreNeverRendered) {
  const CameraRun r = runCamera(1, noisy());
  EXPECT_GT(r.dropped, 0);
  // Every captured frame is dropped, delivered, overwritten or still in flight; only the kept ones were drawn.
  EXPECT_EQ(static_cast<long>(r.rendered), r.delivered + r.overwritten);
  EXPECT_LE(r.delivered + r.overwritten + r.dropped, r.captured);
  EXPECT_GE(r.delivered + r.overwritten + r.dropped, r.captured - 7);  // in flight: at most the latency's frames
}

TEST(RenderedCamera, TheTwoStepCaptureIsTheOneStepCaptureOfAFrameRenderedInPlace) {
  // CameraSensor::capture of a frame rendered by a Renderer at the capture (the loop before render threads)
  // against RenderedCamera with a render thread: the same frames.
  const CameraSensorParams p = noisy();
  Scene s;
  ASSERT_TRUE(s.m);
  sag::sim::Renderer renderer(s.m, 320, 240);
  CameraSensor sensor(p);
  sag::sim::RgbdFrame img;
  std::vector<Delivery> one_step;
  for (long k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    s.at(t);
    if (const CameraFrame* f = sensor.deliver(t)) one_step.push_back(record(*f, t));
    if (sensor.due(t)) {
      renderer.renderCamera(s.d, s.cam, 320, 240, img);
      sensor.capture(img, t);
    }
  }
  const CameraRun threaded = runCamera(1, p);
  ASSERT_EQ(threaded.frames.size(), one_step.size());
  for (size_t i = 0; i < one_step.size(); ++i) EXPECT_TRUE(threaded.frames[i] == one_step[i]) << "frame " << i;
}

TEST(RenderedCamera, TheNoiseOfAFrameDependsOnItsNumberAndTheSeedOnly) {
  // Two sensors with the same seed develop the same rendered image as frame 0 alike; another seed differs.
  Scene s;
  ASSERT_TRUE(s.m);
  s.at(0);
  sag::sim::Renderer renderer(s.m, 320, 240);
  sag::sim::RgbdFrame img;
  renderer.renderCamera(s.d, s.cam, 320, 240, img);
  auto develop = [&](unsigned seed) {
    CameraSensorParams p;
    p.seed = seed;
    p.latency_s = 0;
    CameraSensor c(p);
    c.capture(img, 0);
    return record(*c.deliver(0), 0).depth_hash;
  };
  EXPECT_EQ(develop(3), develop(3));
  EXPECT_NE(develop(3), develop(4));
}

TEST(RenderedCamera, BadArgumentsAreErrors) {
  Scene s;
  ASSERT_TRUE(s.m);
  EXPECT_THROW(RenderedCamera(s.m, 5, 320, 240, 1, {}), std::out_of_range);
  EXPECT_THROW(RenderedCamera(s.m, s.cam, 320, 240, -1, {}), std::invalid_argument);
  EXPECT_THROW(RenderedCamera(s.m, s.cam, 4000, 240, 1, {}), std::runtime_error);  // beyond offwidth
}

}  // namespace
