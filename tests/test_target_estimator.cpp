// Moving-target estimator: model choice (held, carried, thrown, caught), accuracy against the noise it is fed,
// the image motion it predicts, and its handling of gaps, stale and non-finite input. Synthetic measurements:
// the true position plus Gaussian noise (1 cm per axis, seeded std::mt19937) at 30 Hz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "support/alloc_counter.h"
#include "robot/vision/target_estimator.h"

using namespace sag::vision;

namespace {

constexpr double kFrame = 1.0 / 30.0;  // camera period [s]
constexpr double kSigma = 0.01;        // measurement noise per axis [m]
const Eigen::Vector3d kG(0, 0, -9.81);

// The toss of the brief: released at (0, 1.25, 1.05), lands 2.5 m away at the same height after 0.6 s.
constexpr double kFlight = 0.6;
const Eigen::Vector3d kRelease(0, 1.25, 1.05);
const Eigen::Vector3d kV0(0, -2.5 / kFlight, 9.81 * kFlight / 2);  // (0, -4.17, 2.94) m/s

struct State {
  Eigen::Vector3d p, v;
};
using Truth = std::function<State(double)>;

// Held still until t_r, then free flight.
State tossAt(double t, double t_r) {
  if (t < t_r) return {kRelease, Eigen::Vector3d::Zero()};
  const double tau = t - t_r;
  return {kRelease + kV0 * tau + 0.5 * tau * tau * kG, kV0 + tau * kG};
}

// One measurement and what the estimator said right after it (predict at its stamp).
struct Sample {
  double t;
  State truth;
  TargetPrediction est;
  TargetEvent event;
};

// Feeds truth(t0 + k kFrame) + noise for k = 0 .. while t <= t_end.
std::vector<Sample> run(TargetEstimator& est, const Truth& truth, double t0, double t_end, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, kSigma);
  std::vector<Sample> out;
  for (int k = 0;; ++k) {
    const double t = t0 + k * kFrame;
    if (t > t_end + 1e-9) break;
    const State s = truth(t);
    const Eigen::Vector3d z = s.p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.onMeasurement(t, z);
    out.push_back({t, s, est.predict(t), est.lastEvent()});
  }
  return out;
}

// Standard deviations per axis of the filters fed with 1 cm at 30 Hz, from their covariance recursion
// (initialised with p = z, v = 0, v std 3 m/s; the numbers the filters themselves report in cov_p, cov_v):
//   Ballistic after 8 updates: p 0.62 cm, v 0.042 m/s; extrapolated by 0.1 s: p 1.0 cm.
//   ConstantVelocity from 6 updates on (steady): p 0.75 cm, v 0.14 m/s; prediction one frame ahead 1.12 cm
//   (after 3 updates: p 0.84 cm, v 0.17 m/s).
// The tests bound the worst error over all frames of all seeds, hundreds of (correlated) samples: at the
// p = 1e-5 quantile of an isotropic error with that per-axis sigma, so a filter that is right fails a bound with
// well under 1 % probability: 5.1 sigma for a 3-D norm (chi-square 3 dof: 25.9), 4.8 sigma for a 2-D one (23.0).
constexpr double kNorm3 = 5.1, kNorm2 = 4.8, kNees3 = 25.9;
constexpr double kBallP8 = 0.0062, kBallV8 = 0.042, kBallP8Ahead = 0.010;
constexpr double kCvPred = 0.0112;

// Release phases within a frame, one per seed, so the first post-release frame sees 0..1 frame of flight.
double releaseTime(unsigned seed) { return 1.0 + kFrame * ((seed * 7) % 10) / 10.0; }
constexpr unsigned kSeeds = 20;

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// The toss: held 1 s, then thrown.

TEST(TargetEstimator, TossIsConstantVelocityWhileHeldAndBallisticSoonAfterRelease) {
  // Information limit: separating g from 0 takes the curvature of several frames. A quadratic fit of N frames
  // with 1 cm noise estimates the acceleration with std 4.8 m/s^2 for N = 5, 2.0 m/s^2 for N = 7 (g = 5 sigma).
  // The release is seen on the first or second frame after it (a frame may see a fraction of a frame of
  // flight), confirmed and re-initialised one frame later; one update goes to the velocity, then min_updates = 5
  // NIS samples: by the NIS ratio the switch comes 6 frames after the release at the earliest (a handover by
  // the gate, when the CV filter fails twice in a row, can be earlier). Over 300 seeds it came 4..11 frames
  // after (median 8); the bound is that worst case.
  constexpr int kMaxSwitchFrames = 11, kMaxMedianSwitchFrames = 8;
  // Accuracy in the last half of the flight (>= 8 ballistic updates), once Ballistic (a late switch, 10 or 11
  // frames, leaves the first frames of the last half to the lagging CV filter: counted, not bounded), 3-D norm:
  constexpr double kMaxPosErr = kNorm3 * kBallP8;  // 3.2 cm [m]
  constexpr double kMaxVelErr = kNorm3 * kBallV8;  // 0.21 m/s [m/s]
  constexpr double kMaxNees = kNees3;              // with the filter's own position covariance

  int worst_switch = 0, sum_switch = 0, late_cv = 0;
  double worst_p = 0, worst_v = 0, worst_nees = 0;
  std::vector<int> latencies;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const double t_r = releaseTime(seed);
    TargetEstimator est;
    const auto samples = run(est, [&](double t) { return tossAt(t, t_r); }, 0.0, t_r + kFlight, seed);
    int switch_frame = -1, frames_after = 0;
    for (const Sample& s : samples) {
      if (s.t < t_r) {
        ASSERT_EQ(s.est.model, TargetModel::ConstantVelocity) << "seed " << seed << " held, t " << s.t;
        continue;
      }
      ++frames_after;
      if (switch_frame < 0 && s.est.model == TargetModel::Ballistic) switch_frame = frames_after;
      if (switch_frame > 0) {
        EXPECT_EQ(s.est.model, TargetModel::Ballistic) << "seed " << seed << " t " << s.t;
      }
      if (s.t - t_r >= kFlight / 2) {
        if (s.est.model != TargetModel::Ballistic) {
          ++late_cv;
          continue;
        }
        const Eigen::Vector3d ep = s.est.p - s.truth.p, ev = s.est.v - s.truth.v;
        worst_p = std::max(worst_p, ep.norm());
        worst_v = std::max(worst_v, ev.norm());
        worst_nees = std::max(worst_nees, ep.dot(s.est.cov_p.ldlt().solve(ep)));
      }
    }
    ASSERT_GT(switch_frame, 0) << "seed " << seed << ": never Ballistic";
    latencies.push_back(switch_frame);
    worst_switch = std::max(worst_switch, switch_frame);
    sum_switch += switch_frame;
    EXPECT_EQ(est.resets(), 1) << "seed " << seed << ": the release is one gate re-initialisation";
  }
  std::sort(latencies.begin(), latencies.end());
  std::printf("toss, %u seeds: switch to Ballistic %d..%d frames after release (median %d, mean %.2f); "
              "last half of flight: %d frames still CV, |dp| <= %.4f m, |dv| <= %.4f m/s, NEES <= %.2f\n",
              kSeeds, latencies.front(), worst_switch, latencies[kSeeds / 2], double(sum_switch) / kSeeds, late_cv,
              worst_p, worst_v, worst_nees);
  EXPECT_LE(worst_switch, kMaxSwitchFrames);
  EXPECT_LE(latencies[kSeeds / 2], kMaxMedianSwitchFrames);
  EXPECT_LT(worst_p, kMaxPosErr);
  EXPECT_LT(worst_v, kMaxVelErr);
  EXPECT_LT(worst_nees, kMaxNees);
}

TEST(TargetEstimator, PredictionBridgesThreeDroppedFramesInFlight) {
  // The three frames after tau ~ 0.37 s (after the latest switch, 11 frames) are lost: predict() 100 ms after
  // the last one. Ballistic extrapolation
  // only adds the velocity error times dt (and the small process noise): 1.0 cm per axis (see kBallP8Ahead).
  constexpr double kMaxErr = kNorm3 * kBallP8Ahead;  // 5.1 cm [m]
  double worst = 0, worst_nees = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const double t_r = releaseTime(seed);
    TargetEstimator est;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, kSigma);
    int drop_from = -1;  // the frame after the first fused one with tau >= 0.37 s
    for (int k = 0; k * kFrame <= t_r + kFlight; ++k) {
      const double t = k * kFrame;
      const State s = tossAt(t, t_r);
      const Eigen::Vector3d z = s.p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      if (drop_from >= 0 && k >= drop_from && k < drop_from + 3) {
        if (k == drop_from + 2) {
          const TargetPrediction pr = est.predict(t);
          ASSERT_TRUE(pr.valid);
          EXPECT_NEAR(pr.age_s, 0.1, 1e-9);
          EXPECT_EQ(pr.model, TargetModel::Ballistic);
          const Eigen::Vector3d e = pr.p - s.p;
          worst = std::max(worst, e.norm());
          worst_nees = std::max(worst_nees, e.dot(pr.cov_p.ldlt().solve(e)));
        }
        continue;  // lost
      }
      est.onMeasurement(t, z);
      if (k == drop_from + 3) {
        EXPECT_EQ(est.lastEvent(), TargetEvent::Updated) << "the gap broke the track";
      }
      if (drop_from < 0 && t - t_r >= 0.37 && est.lastEvent() == TargetEvent::Updated) drop_from = k + 1;
    }
    ASSERT_GE(drop_from, 0);
    EXPECT_EQ(est.resets(), 1);  // only the release
  }
  std::printf("100 ms extrapolation over 3 dropped frames, %u seeds: |dp| <= %.4f m, NEES <= %.2f\n", kSeeds,
              worst, worst_nees);
  EXPECT_LT(worst, kMaxErr);
  EXPECT_LT(worst_nees, kNees3);
}

// ---------------------------------------------------------------------------------------------------------------
// Image motion of the target.

TEST(TargetFeatureRate, MatchesTheDerivativeOfTheProjection) {
  // x(h) = (X + h vx) / (Z + h vz): central differences, h = 1e-6 on values of size ~1: round-off ~ 1e-16 /
  // 1e-6 = 1e-10, truncation h^2 x''' / 6 ~ 1e-12.
  constexpr double h = 1e-6, kTol = 1e-8;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.4 + 2.0 * (u(rng) + 1.0));
    const Eigen::Vector3d v(3 * u(rng), 3 * u(rng), 3 * u(rng));
    auto proj = [&](double s) {
      const Eigen::Vector3d q = p + s * v;
      return Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
    };
    const Eigen::Vector2d fd = (proj(h) - proj(-h)) / (2 * h);
    const Eigen::Vector3d r = targetFeatureRate(p, v);
    EXPECT_NEAR(r.x(), fd.x(), kTol);
    EXPECT_NEAR(r.y(), fd.y(), kTol);
    EXPECT_EQ(r.z(), 0.0);
  }
  EXPECT_EQ(targetFeatureRate({0.1, 0.2, 0.0}, {1, 1, 1}), Eigen::Vector3d::Zero());
  EXPECT_EQ(targetFeatureRate({0.1, 0.2, -1.0}, {1, 1, 1}), Eigen::Vector3d::Zero());
}

TEST(TargetFeatureRate, PredictedImageMotionOfTheTossFromACameraBesideIt) {
  // A still camera 2.5 m from the throw line (x = 0), at mid-throw, looking along -x world: optical z = -x_w,
  // y (down) = -z_w, x (right) = +y_w. The true x rate is vy / 2.5 = -1.67 1/s, the y rate -vz / 2.5 in
  // [-1.2, 1.2] 1/s. From the apex to 3/4 of the flight (Ballistic, >= 8 updates): the rate error is mostly
  // |dv| / Z = 0.042 / 2.5 = 0.017 1/s per axis; the position error adds dZ |rate| / Z = 0.0062 * 1.7 / 2.5 =
  // 0.004 and dx vz / Z = 0.0025 * 2.9 / 2.5 = 0.003 1/s: 0.018 1/s per axis.
  constexpr double kMaxRateErr = kNorm2 * 0.018;  // 0.086 1/s [1/s]
  Eigen::Matrix3d R_wc;  // world <- optical
  R_wc.col(0) = Eigen::Vector3d(0, 1, 0);
  R_wc.col(1) = Eigen::Vector3d(0, 0, -1);
  R_wc.col(2) = Eigen::Vector3d(-1, 0, 0);
  const Eigen::Vector3d c(2.5, 0.0, 1.25);
  auto project = [&](const Eigen::Vector3d& p_w) {
    const Eigen::Vector3d q = R_wc.transpose() * (p_w - c);
    return Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
  };
  double worst = 0, worst_true = 0;
  int n = 0, not_ballistic = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const double t_r = releaseTime(seed);
    TargetEstimator est;
    const auto samples = run(est, [&](double t) { return tossAt(t, t_r); }, 0.0, t_r + kFlight, seed);
    for (const Sample& s : samples) {
      const double tau = s.t - t_r;
      if (tau < 0.3 || tau > 0.45) continue;  // from the apex to 3/4 of the flight
      if (s.est.model != TargetModel::Ballistic) {  // a late switch (10, 11 frames): counted
        ++not_ballistic;
        continue;
      }
      ++n;
      // Z is constant (the throw is in the plane x_w = 0), x and y are parabolas: the central difference is
      // exact up to round-off.
      constexpr double h = 1e-5;
      const Eigen::Vector2d true_rate =
          (project(tossAt(s.t + h, t_r).p) - project(tossAt(s.t - h, t_r).p)) / (2 * h);
      const Eigen::Vector3d rate = targetFeatureRate(R_wc.transpose() * (s.est.p - c), R_wc.transpose() * s.est.v);
      worst = std::max(worst, (rate.head<2>() - true_rate).norm());
      worst_true = std::max(worst_true, true_rate.norm());
    }
  }
  std::printf("image motion of the toss from the apex to 3/4 of the flight, %u seeds, %d frames (%d not yet "
              "Ballistic): |d(xdot, ydot)| <= %.4f 1/s (true |rate| <= %.2f)\n",
              kSeeds, n, not_ballistic, worst, worst_true);
  EXPECT_GT(worst_true, 1.6);
  EXPECT_LT(worst, kMaxRateErr);
}

// ---------------------------------------------------------------------------------------------------------------
// Held and carried, caught.

TEST(TargetEstimator, ObjectCarriedByAHandStaysConstantVelocity) {
  // 0.5 s still, a min-jerk move of 0.5 m in 1 s (up and sideways: peak speed 0.94 m/s, peak acceleration
  // 5.77 * 0.5 = 2.9 m/s^2, within accel_noise_cv), 0.5 s still.
  const Eigen::Vector3d p0(0.2, 0.8, 0.9), d = Eigen::Vector3d(0.6, -0.48, 0.64).normalized() * 0.5;
  auto hand = [&](double t) -> State {
    const double s = std::clamp(t - 0.5, 0.0, 1.0);
    const double pos = 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5);
    const double vel = (s > 0 && s < 1) ? 30 * s * s - 60 * s * s * s + 30 * std::pow(s, 4) : 0.0;
    return {p0 + pos * d, vel * d};
  };
  // Two error sources. Lag under a constant acceleration a (steady alpha-beta filter of accel_noise_cv = 3,
  // T = 1/30, 1 cm: alpha 0.56, beta 0.22): position (1 - alpha) a T^2 / beta = 0.64 cm, velocity
  // a T (alpha / beta - 1/2) = 0.19 m/s, innovation a T^2 / beta = 1.45 cm, at the peak 2.9 m/s^2. Noise through
  // the same steady gains (the error recursion e+ = (I - K H) F e - K n): 0.68 cm, 0.077 m/s per axis (the
  // filter's own covariance, 0.75 cm and 0.14 m/s, also counts its white-acceleration allowance, which a smooth
  // hand does not use). Bounds: lag + 5.1 sigma. A frame held back by the gate (Deferred, rare) shows the
  // prediction one frame ahead: bounded with the filter's own 1.12 cm.
  constexpr double kNoiseP = 0.0068, kNoiseV = 0.077;
  constexpr double kMaxPosErr = 0.0064 + kNorm3 * kNoiseP;    // 4.1 cm [m]
  constexpr double kMaxPredErr = 0.0145 + kNorm3 * kCvPred;   // 7.2 cm [m]
  constexpr double kMaxVelErr = 0.19 + kNorm3 * kNoiseV;      // 0.58 m/s [m/s]
  // RMS over all runs: the noise, sqrt(3) sigma, with the peak lag added in quadrature, 10 % margin for the
  // finite sample.
  const double kMaxPosRms = 1.1 * std::hypot(std::sqrt(3.0) * kNoiseP, 0.0064);  // 1.5 cm [m]
  const double kMaxVelRms = 1.1 * std::hypot(std::sqrt(3.0) * kNoiseV, 0.19);    // 0.26 m/s [m/s]
  double worst_p = 0, worst_pred = 0, worst_v = 0, sum_p2 = 0, sum_v2 = 0;
  int n = 0, ball_resets = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    TargetEstimator est;
    const auto samples = run(est, hand, 0.0, 2.0, seed);
    for (size_t i = 0; i < samples.size(); ++i) {
      const Sample& s = samples[i];
      ASSERT_EQ(s.est.model, TargetModel::ConstantVelocity) << "seed " << seed << " t " << s.t;
      if (i < 10) continue;  // the initial convergence (v from 0, variance 9 m^2/s^2)
      const double ep = (s.est.p - s.truth.p).norm(), ev = (s.est.v - s.truth.v).norm();
      if (s.event == TargetEvent::Deferred) {
        worst_pred = std::max(worst_pred, ep);
        continue;
      }
      worst_p = std::max(worst_p, ep);
      worst_v = std::max(worst_v, ev);
      sum_p2 += ep * ep;
      sum_v2 += ev * ev;
      ++n;
    }
    EXPECT_EQ(est.resets(), 0);
    EXPECT_EQ(est.filterResets(TargetModel::ConstantVelocity), 0);
    ball_resets += est.filterResets(TargetModel::Ballistic);
  }
  const double rms_p = std::sqrt(sum_p2 / n), rms_v = std::sqrt(sum_v2 / n);
  std::printf("carried (min-jerk 0.5 m / 1 s), %u seeds: always ConstantVelocity; |dp| <= %.4f m (rms %.4f), "
              "|dv| <= %.3f m/s (rms %.3f), held-back frames |dp| <= %.4f m; the ballistic filter restarted "
              "alone %.1f times per run\n",
              kSeeds, worst_p, rms_p, worst_v, rms_v, worst_pred, double(ball_resets) / kSeeds);
  EXPECT_LT(worst_p, kMaxPosErr);
  EXPECT_LT(worst_pred, kMaxPredErr);
  EXPECT_LT(worst_v, kMaxVelErr);
  EXPECT_LT(rms_p, kMaxPosRms);
  EXPECT_LT(rms_v, kMaxVelRms);
}

TEST(TargetEstimator, CatchReinitialisesAndConvergesToTheStillObject) {
  // Caught 0.45 s into the flight (at 4.8 m/s): a sudden stop, the next frames are 0..16 cm, then 16..32 cm from
  // the ballistic prediction. After the re-initialisation (on the 2nd or 3rd frame after the stop) the
  // ConstantVelocity filter fits a still object: 0.2 s (6 frames) after the stop it has >= 3 updates, std
  // 0.84 cm and 0.17 m/s per axis by its covariance recursion (steady: 0.75 cm, 0.14 m/s).
  constexpr double kTau = 0.45, kSettle = 0.2;
  constexpr double kMaxPosErr = kNorm3 * 0.0084;  // 4.3 cm [m]
  constexpr double kMaxSpeed = kNorm3 * 0.17;     // 0.87 m/s [m/s]
  double worst_p = 0, worst_v = 0;
  int worst_gate_frame = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const double t_r = releaseTime(seed), t_c = t_r + kTau;
    const Eigen::Vector3d p_c = tossAt(t_c, t_r).p;
    TargetEstimator est;
    auto truth = [&](double t) -> State {
      return t < t_c ? tossAt(t, t_r) : State{p_c, Eigen::Vector3d::Zero()};
    };
    const auto samples = run(est, truth, 0.0, t_c + 1.0, seed);
    int gate_frame = -1, frames_after = 0;
    for (const Sample& s : samples) {
      if (s.t < t_c) continue;
      ++frames_after;
      if (gate_frame < 0 && s.event == TargetEvent::ReinitGate) gate_frame = frames_after;
      if (gate_frame > 0) {
        EXPECT_EQ(s.est.model, TargetModel::ConstantVelocity) << "seed " << seed << " t " << s.t;
      }
      if (s.t - t_c >= kSettle) {
        worst_p = std::max(worst_p, (s.est.p - p_c).norm());
        worst_v = std::max(worst_v, s.est.v.norm());
      }
    }
    ASSERT_GT(gate_frame, 0) << "seed " << seed << ": no gate re-initialisation at the catch";
    worst_gate_frame = std::max(worst_gate_frame, gate_frame);
    EXPECT_EQ(est.resets(), 2) << "seed " << seed << ": release and catch";
  }
  std::printf("catch, %u seeds: gate re-initialisation <= %d frames after the stop; from %.1f s after it "
              "|dp| <= %.4f m, |v| <= %.3f m/s\n",
              kSeeds, worst_gate_frame, kSettle, worst_p, worst_v);
  // The first frame after the stop misses 0 .. 1 frame of motion (0 .. 16 cm, it may pass); the one after it
  // fails too, confirming: re-initialised on the 2nd or 3rd frame.
  EXPECT_LE(worst_gate_frame, 3);
  EXPECT_LT(worst_p, kMaxPosErr);
  EXPECT_LT(worst_v, kMaxSpeed);
}

// ---------------------------------------------------------------------------------------------------------------
// Gaps, stale and non-finite input.

TEST(TargetEstimator, GapsStaleStampsAndNonFiniteInput) {
  TargetEstimatorParams p;
  TargetEstimator est(p);
  EXPECT_EQ(est.model(), TargetModel::None);
  EXPECT_FALSE(est.predict(0.0).valid);
  EXPECT_TRUE(std::isnan(est.nis(TargetModel::ConstantVelocity)));

  const Eigen::Vector3d a(0.5, 0.2, 1.0);
  EXPECT_TRUE(est.onMeasurement(1.0, a));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Initialised);
  EXPECT_EQ(est.model(), TargetModel::ConstantVelocity);
  EXPECT_EQ(est.updates(), 1);
  for (int k = 1; k <= 5; ++k) EXPECT_TRUE(est.onMeasurement(1.0 + k * kFrame, a));
  EXPECT_EQ(est.updates(), 6);
  const double t_last = est.lastStamp();

  // predict(): the initial state is p = z, v = 0; valid up to max_predict_s, not before the last stamp.
  const TargetPrediction now = est.predict(t_last);
  ASSERT_TRUE(now.valid);
  EXPECT_LT((now.p - a).norm(), 1e-9);
  EXPECT_EQ(now.age_s, 0.0);
  EXPECT_TRUE(est.predict(t_last + p.max_predict_s - 1e-6).valid);
  const TargetPrediction late = est.predict(t_last + p.max_predict_s + 1e-6);
  EXPECT_FALSE(late.valid);
  EXPECT_TRUE(std::isnan(late.p.x()));
  EXPECT_NEAR(late.age_s, p.max_predict_s + 1e-6, 1e-12);
  EXPECT_FALSE(est.predict(t_last - 1e-3).valid);
  EXPECT_FALSE(est.predict(std::nan("")).valid);

  // Non-finite input and stale stamps: ignored, counted, the state unchanged.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(est.onMeasurement(t_last + kFrame, Eigen::Vector3d(nan, 0, 1)));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Ignored);
  EXPECT_FALSE(est.onMeasurement(t_last + kFrame, Eigen::Vector3d(0, inf, 1)));
  EXPECT_FALSE(est.onMeasurement(nan, a));
  EXPECT_FALSE(est.onMeasurement(t_last, a));         // equal stamp
  EXPECT_FALSE(est.onMeasurement(t_last - 0.01, a));  // older stamp
  EXPECT_EQ(est.ignored(), 5);
  EXPECT_EQ(est.updates(), 6);
  EXPECT_EQ(est.lastStamp(), t_last);
  const TargetPrediction after = est.predict(t_last);
  EXPECT_EQ(after.p, now.p);
  EXPECT_EQ(after.v, now.v);
  EXPECT_EQ(after.cov_p, now.cov_p);

  // A gap shorter than max_gap_s bridges (the object still where it was); a longer one re-initialises.
  EXPECT_TRUE(est.onMeasurement(t_last + 0.9 * p.max_gap_s, a));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Updated);
  EXPECT_EQ(est.resets(), 0);
  const Eigen::Vector3d b(-0.3, 0.4, 0.8);  // elsewhere, after the gap: no gate needed
  const double t_gap = est.lastStamp() + p.max_gap_s + 1e-3;
  EXPECT_TRUE(est.onMeasurement(t_gap, b));
  EXPECT_EQ(est.lastEvent(), TargetEvent::ReinitGap);
  EXPECT_EQ(est.resets(), 1);
  EXPECT_EQ(est.updates(), 1);
  EXPECT_EQ(est.model(), TargetModel::ConstantVelocity);
  const TargetPrediction re = est.predict(t_gap);
  EXPECT_EQ(re.p, b);
  EXPECT_EQ(re.v, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(re.cov_v(0, 0), p.init_speed_sigma * p.init_speed_sigma);
  EXPECT_TRUE(std::isnan(est.nis(TargetModel::Ballistic)));  // fresh averages

  // One wild measurement (another blob): held back, then dropped when the next one fits the track.
  for (int k = 1; k <= 5; ++k) est.onMeasurement(t_gap + k * kFrame, b);
  const Eigen::Vector3d c(0.3, -0.4, 0.8);
  const TargetPrediction before = est.predict(t_gap + 6 * kFrame);
  EXPECT_TRUE(est.onMeasurement(t_gap + 6 * kFrame, c));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Deferred);
  EXPECT_EQ(est.predict(t_gap + 6 * kFrame).p, before.p);  // not fused
  EXPECT_EQ(est.lastStamp(), t_gap + 5 * kFrame);
  EXPECT_FALSE(est.onMeasurement(t_gap + 6 * kFrame, b));  // not newer than the held-back one
  EXPECT_TRUE(est.onMeasurement(t_gap + 7 * kFrame, b));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Updated);
  EXPECT_EQ(est.outliers(), 1);
  EXPECT_EQ(est.resets(), 1);
  EXPECT_LT((est.predict(est.lastStamp()).p - b).norm(), 1e-9);

  // Re-found elsewhere within the gap time: two measurements in a row the track cannot explain. The filters
  // restart on the first; the second, at the same place, is fused.
  EXPECT_TRUE(est.onMeasurement(t_gap + 8 * kFrame, c));
  EXPECT_EQ(est.lastEvent(), TargetEvent::Deferred);
  EXPECT_TRUE(est.onMeasurement(t_gap + 9 * kFrame, c));
  EXPECT_EQ(est.lastEvent(), TargetEvent::ReinitGate);
  EXPECT_EQ(est.resets(), 2);
  EXPECT_EQ(est.updates(), 2);
  EXPECT_EQ(est.model(), TargetModel::ConstantVelocity);
  EXPECT_EQ(est.lastStamp(), t_gap + 9 * kFrame);
  EXPECT_LT((est.predict(est.lastStamp()).p - c).norm(), 1e-9);
  EXPECT_LT(est.predict(est.lastStamp()).v.norm(), 1e-9);

  est.reset();
  EXPECT_EQ(est.model(), TargetModel::None);
  EXPECT_EQ(est.resets(), 0);
  EXPECT_EQ(est.ignored(), 0);
  EXPECT_EQ(est.updates(), 0);
  EXPECT_FALSE(est.predict(t_gap).valid);
  EXPECT_TRUE(est.onMeasurement(0.0, a));  // an earlier clock after reset() is fine
  EXPECT_EQ(est.lastEvent(), TargetEvent::Initialised);
}

// ---------------------------------------------------------------------------------------------------------------
// Determinism, no allocation.

TEST(TargetEstimator, DeterministicAndAllocationFree) {
  const double t_r = releaseTime(1);
  std::vector<Eigen::Vector3d> z;
  std::vector<double> t;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, kSigma);
  for (int k = 0; k * kFrame <= t_r + kFlight; ++k) {
    t.push_back(k * kFrame);
    z.push_back(tossAt(k * kFrame, t_r).p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  z[40].x() = std::numeric_limits<double>::quiet_NaN();  // one bad frame on the way
  std::vector<TargetPrediction> out[2];
  for (auto& o : out) o.resize(2 * z.size());
  long allocations = 0;
  for (int r = 0; r < 2; ++r) {
    TargetEstimator est;
    AllocationScope scope;
    for (size_t k = 0; k < z.size(); ++k) {
      est.onMeasurement(t[k], z[k]);
      out[r][2 * k] = est.predict(t[k]);
      out[r][2 * k + 1] = est.predict(t[k] + 0.5 * kFrame);
    }
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0);
  for (size_t k = 0; k < out[0].size(); ++k) {
    ASSERT_EQ(out[0][k].valid, out[1][k].valid);
    ASSERT_EQ(out[0][k].model, out[1][k].model);
    ASSERT_EQ(out[0][k].p, out[1][k].p) << k;  // bitwise
    ASSERT_EQ(out[0][k].v, out[1][k].v) << k;
  }
  EXPECT_EQ(out[0].back().model, TargetModel::Ballistic);
}
