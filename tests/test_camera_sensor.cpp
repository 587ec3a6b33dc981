// The D435i-like sensor model: rate, latency, depth noise law, dropped frames, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/camera_sensor.h"
#include "support/camera_fixtures.h"

using namespace sag::sim;

namespace {
using sag::test::flatFrame;
constexpr double kDt = 0.001;
}  // namespace

TEST(CameraSensor, FramesAt30HzArriveOneFrameLate) {
  CameraSensorParams p;
  p.noise_scale = 0;
  CameraSensor cam(p);
  const RgbdFrame f = flatFrame(1.0f);
  int captured = 0, delivered = 0;
  double max_age = 0, min_age = 1;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * kDt;
    if (const CameraFrame* d = cam.deliver(t)) {
      ++delivered;
      max_age = std::max(max_age, t - d->stamp_s);
      min_age = std::min(min_age, t - d->stamp_s);
    }
    if (cam.due(t)) {
      cam.capture(f, t);
      ++captured;
    }
  }
  EXPECT_NEAR(captured, 91, 1);  // 3 s at 30 Hz (t = 0 included)
  EXPECT_NEAR(delivered, captured - 1, 1);
  // Delivered 1/30 s after capture, to the 1 ms tick.
  EXPECT_GE(min_age, p.latency_s - 1e-9);
  EXPECT_LE(max_age, p.latency_s + kDt + 1e-9);
}

TEST(CameraSensor, DepthNoiseFollowsTheD435iRmsLaw) {
  CameraSensorParams p;  // subpixel 0.08, B = 50 mm, f = 390 px: RMS(2 m) = 4 * 0.08 / 19.5 = 16.4 mm
  CameraSensor cam(p);
  const RgbdFrame f = flatFrame(2.0f, 200, 200);
  cam.capture(f, 0.0);
  const CameraFrame* d = cam.deliver(1.0);
  ASSERT_NE(d, nullptr);
  double sum = 0, sq = 0;
  for (float z : d->image.depth_m) {
    sum += z - 2.0;
    sq += (z - 2.0) * (z - 2.0);
  }
  const double n = d->image.depth_m.size();
  const double rms = std::sqrt(sq / n);
  const double expected = 2.0 * 2.0 * 0.08 / (390.0 * 0.05);
  EXPECT_NEAR(cam.depthRms(2.0), expected, 1e-12);
  // 40000 samples: the sample RMS is within ~1% (3 sigma) of the law, the mean within 3 sigma/sqrt(n).
  EXPECT_NEAR(rms, expected, 0.02 * expected);
  EXPECT_NEAR(sum / n, 0.0, 3 * expected / std::sqrt(n));
}

TEST(CameraSensor, DepthNoiseIsGaussianAndIndependentFromPixelToPixel) {
  // The noise is drawn from a table of normal quantiles (camera_sensor.cpp): its shape, not only its RMS.
  CameraSensorParams p;
  CameraSensor cam(p);
  const RgbdFrame f = flatFrame(2.0f, 400, 400);
  cam.capture(f, 0.0);
  const CameraFrame* d = cam.deliver(1.0);
  ASSERT_NE(d, nullptr);
  const double sigma = cam.depthRms(2.0);
  const auto& z = d->image.depth_m;
  const double n = z.size();
  double in1 = 0, in2 = 0, m4 = 0, lag = 0;
  for (size_t i = 0; i < z.size(); ++i) {
    const double e = (z[i] - 2.0) / sigma;
    in1 += std::abs(e) < 1;
    in2 += std::abs(e) < 2;
    m4 += e * e * e * e;
    if (i + 1 < z.size()) lag += e * (z[i + 1] - 2.0) / sigma;
  }
  // 160000 samples: a fraction p is within sqrt(p (1 - p) / n) ~ 0.12% (1 sigma); 4 sigma bounds. The fourth
  // moment of N(0, 1) is 3 (its standard error sqrt(96 / n) ~ 0.025); the neighbours' correlation 0 +- 1/sqrt(n).
  EXPECT_NEAR(in1 / n, 0.6827, 4 * std::sqrt(0.6827 * 0.3173 / n));
  EXPECT_NEAR(in2 / n, 0.9545, 4 * std::sqrt(0.9545 * 0.0455 / n));
  EXPECT_NEAR(m4 / n, 3.0, 4 * std::sqrt(96.0 / n));
  EXPECT_NEAR(lag / n, 0.0, 4 / std::sqrt(n));
}

TEST(CameraSensor, OutOfRangeDepthIsInvalidAndDropsFollowTheirProbability) {
  CameraSensorParams p;
  p.drop_probability = 0.2;
  CameraSensor cam(p);
  const RgbdFrame close = flatFrame(0.1f), far = flatFrame(15.0f);
  int kept = 0;
  for (int k = 0; k < 2000; ++k) {
    const bool ok = cam.capture(k % 2 ? close : far, k / 30.0);
    if (const CameraFrame* d = cam.deliver(k / 30.0 + 1.0)) {
      EXPECT_EQ(d->image.depth_m[0], 0.0f);  // 0.1 m is below min-Z, 15 m beyond the range
    }
    kept += ok;
  }
  // Binomial(2000, 0.8): mean 1600, sigma 17.9.
  EXPECT_NEAR(kept, 1600, 4 * 17.9);
  EXPECT_EQ(cam.dropped(), 2000 - kept);
}

TEST(CameraSensor, TheSameSeedGivesTheSameNoise) {
  CameraSensorParams p;
  p.seed = 7;
  CameraSensor a(p), b(p);
  const RgbdFrame f = flatFrame(1.5f);
  a.capture(f, 0);
  b.capture(f, 0);
  EXPECT_EQ(a.deliver(1)->image.depth_m, b.deliver(1)->image.depth_m);
}
