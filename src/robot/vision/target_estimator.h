// Moving-target estimator (not in the paper): the 3-D object position measured in each camera frame is
// filtered into a position and velocity that can be extrapolated to the control time, e.g. to feed the IBVS
// the image motion the target causes by itself (targetFeatureRate()).
//
// Two Kalman filters run side by side on the same measurements, state x = [p; v] (world frame, [m], [m/s]):
//   ConstantVelocity  white-acceleration model, accel_noise_cv a few m/s^2: an object at rest, or carried by a
//                     hand (min-jerk motions of 0.5 m in 1 s peak at ~3 m/s^2).
//   Ballistic         free flight: the known acceleration `gravity` enters the prediction as an input, and only
//                     a small white acceleration (drag, model error) is added.
// Both use the piecewise-constant white acceleration model for a step dt (Bar-Shalom's DWNA, sigma_a in m/s^2):
//   F = [I dt I; 0 I],  G = [dt^2/2 I; dt I],  Q = sigma_a^2 G G^T,  x+ = F x (+ G g for Ballistic),
// measurement z = H x + noise, H = [I 0], R = meas_noise^2 I; Joseph-form update.
//
// Model choice by innovation: each filter keeps an exponentially-forgotten average of its normalised innovation
// squared NIS = y^T S^-1 y (expected value 3 for the right model; weights nis_forgetting^k, normalised, so the
// average is that of the samples, not of a prior). The other model is selected only when its average is
// switch_ratio times lower and both filters have min_updates samples since the last re-initialisation
// (hysteresis: a few lucky samples do not switch). The first update after an initialisation gives no sample:
// two points fix a velocity for either model, so it says nothing about which one fits.
// How fast a release can be recognised is set by the noise: a quadratic fit of N frames with 1 cm noise at
// 30 Hz estimates the acceleration with std 4.8 m/s^2 for N = 5, 2.0 m/s^2 for N = 7, so g stands out only
// after ~7 frames; the CV filter (3 m/s^2 of white acceleration) also bends towards a parabola. Measured: the
// switch comes 4 to 11 frames after the release (median 8, 300 simulated tosses), see the tests.
//
// Gate: an innovation with NIS > gate_chi2 (chi-square, 3 dof) is not explained by that filter.
//   - the selected filter fails: the measurement is held back (not fused; predict() goes on extrapolating the
//     track). If the next one passes, it was an outlier and is dropped (a wrong blob, a depth glitch: harmless).
//     If the next one fails too:
//       - the other filter explains the second, and is established (handover_updates updates since its own
//         initialisation, or as many as the selected one): it takes over (Handover; the first is fused too if
//         it explained that one), e.g. from a CV filter lagging a flight the NIS ratio has not yet decided;
//       - otherwise the object was caught (a sudden stop), thrown, or re-found elsewhere: both filters are
//         re-initialised on the held-back measurement, the new one updates them, and ConstantVelocity is
//         selected (the prior: a throw must prove itself). The state is then that of an immediate
//         re-initialisation, one frame later; the model choice is not delayed (the same NIS samples).
//     A young filter's pass is no evidence: re-initialised moments ago (velocity std 3 m/s), it passes almost
//     anything, hence "the selected one fails" rather than "both fail" as the trigger.
//   - only the other filter fails (e.g. the ballistic one while the object rests, the CV one in free flight): it
//     restarts from the selected filter's updated state and covariance (a fresh filter, velocity std 3 m/s,
//     would pass anything for a few frames and look like the better model), and the sample enters its
//     average as gate_chi2 (samples are clipped there: "not explained", not an arbitrarily bad model).
// A measurement more than max_gap_s after the last fused one re-initialises both filters at once. Initialisation:
// p = measurement, v = 0 with std init_speed_sigma per axis (a thrown object is at a few m/s).
//
// Frames and units: world frame, SI units, stamps in seconds of one monotonic clock (capture times).
// Nothing here allocates (fixed-size Eigen only): onMeasurement() and predict() are safe at the control rate.
#pragma once

#include <limits>

#include <Eigen/Dense>

namespace sag::vision {

// Defaults for a ~1 cm RGB-D position at 30 Hz. The switch parameters were chosen on the scenarios of
// tests/test_target_estimator.cpp run with 300 seeds (the test uses 20): min_updates = 5 leaves no false
// Ballistic in the carried and resting runs (3 gives some: right after an initialisation both filters fit any
// 4-5 points), and the weak ratio 1.5 then shortens the tail of the switch latency (a factor 2 leaves the CV
// filter lagging a flight 3x more often).
struct TargetEstimatorParams {
  double meas_noise_m = 0.01;          // std of each coordinate of a measured position [m]
  double accel_noise_cv = 3.0;         // ConstantVelocity white acceleration std [m/s^2]: a hand-carried object
                                       // (min-jerk 0.5 m in 1 s peaks at 2.9 m/s^2); g is then 3.3 sigma
  double accel_noise_ballistic = 0.3;  // Ballistic white acceleration std [m/s^2]: drag on a 0.5 kg bottle at
                                       // 5 m/s is ~0.1 m/s^2
  double init_speed_sigma = 3.0;       // velocity std at initialisation, per axis [m/s]
  double nis_forgetting = 0.7;         // weight of the past in the NIS averages, per sample (~3 frames' memory)
  double switch_ratio = 1.5;           // the other model must have an average NIS this many times lower ...
  int min_updates = 5;                 // ... and both filters this many NIS samples since the re-initialisation
  int handover_updates = 3;            // updates since its own initialisation for the other filter's gate pass
                                       // to count (4 points: velocity std ~0.13 m/s, the gate is informative)
  double gate_chi2 = 16.27;            // chi-square 3 dof, p = 0.001
  double max_gap_s = 0.5;              // a longer gap between measurements re-initialises [s]
  double max_predict_s = 0.3;          // predict() further than this after the last measurement is invalid [s]
  Eigen::Vector3d gravity{0, 0, -9.81};  // world frame [m/s^2]
};

enum class TargetModel { None, ConstantVelocity, Ballistic };
const char* toString(TargetModel m);

// What onMeasurement() did with a measurement (for logs and tests).
enum class TargetEvent {
  Ignored,      // non-finite position or stamp, or a stamp not newer than the last one
  Initialised,  // first measurement (or after reset())
  Updated,      // both filters updated (the non-selected one possibly restarted from the selected one)
  Deferred,     // the selected filter failed the gate: held back for the next measurement to confirm or drop
  Handover,     // the selected filter failed the gate twice in a row, the other (established) passed the second
                // one: the other is selected
  ReinitGate,   // the selected filter failed the gate twice in a row, the other did not take over: both
                // re-initialised on the held-back measurement, this one fused
  ReinitGap,    // more than max_gap_s since the last measurement: re-initialised on the measurement
};
const char* toString(TargetEvent e);

// The selected model's state extrapolated to a time t. When invalid, p and v are NaN.
struct TargetPrediction {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool valid = false;
  Eigen::Vector3d p = Eigen::Vector3d::Constant(kNaN);  // position, world [m]
  Eigen::Vector3d v = Eigen::Vector3d::Constant(kNaN);  // velocity, world [m/s]
  Eigen::Matrix3d cov_p = Eigen::Matrix3d::Constant(kNaN);  // covariance of p (filter + extrapolation) [m^2]
  Eigen::Matrix3d cov_v = Eigen::Matrix3d::Constant(kNaN);  // covariance of v [m^2/s^2]
  TargetModel model = TargetModel::None;
  double age_s = kNaN;  // t - stamp of the last measurement [s]
};

class TargetEstimator {
 public:
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;

  explicit TargetEstimator(const TargetEstimatorParams& p = {});

  // Forget everything: the next measurement initialises (counters are zeroed too).
  void reset();

  // A measured position (world) with its capture stamp [s]. Returns true if it was taken (fused, used for a
  // (re-)initialisation, or held back: see lastEvent()); false if ignored: non-finite input, or a stamp older
  // than or equal to the last one taken.
  bool onMeasurement(double stamp_s, const Eigen::Vector3d& p_world);

  // The selected model's state at time t: extrapolated from the last measurement by the model (ballistic:
  // p + v dt + g dt^2/2), covariance included. Invalid before the first measurement, for t before the last
  // stamp (no smoothing), or when t - last stamp > max_predict_s.
  TargetPrediction predict(double t) const;

  TargetModel model() const { return model_; }     // None before the first measurement
  TargetEvent lastEvent() const { return event_; }  // what the last onMeasurement() call did
  int updates() const { return updates_; }          // measurements fused since the last (re-)initialisation
  double lastStamp() const { return last_stamp_; }  // of the last fused measurement; -inf before one [s]
  int resets() const { return resets_; }            // re-initialisations of both filters (gate + gap)
  int outliers() const { return outliers_; }        // held-back measurements dropped (the next one passed)
  int handovers() const { return handovers_; }      // model switches forced by the gate (Handover events)
  int filterResets(TargetModel m) const;            // restarts of that filter alone (it failed, the selected passed)
  int ignored() const { return ignored_; }          // measurements ignored (non-finite, stale stamp)
  double nis(TargetModel m) const;                  // running NIS average of a filter; NaN before a sample
  const TargetEstimatorParams& params() const { return p_; }

 private:
  struct Filter {
    Vector6d x = Vector6d::Zero();
    Matrix6d P = Matrix6d::Identity();
    double sigma_a = 0;      // white acceleration std [m/s^2]
    bool gravity = false;    // the known gravity input (Ballistic)
    int since_init = 0;      // updates since this filter's own initialisation
    double nis_num = 0;      // forgotten sum of NIS samples ...
    double nis_den = 0;      // ... and of their weights: average = num / den
    int samples = 0;         // NIS samples since the last joint re-initialisation
    int solo_resets = 0;
  };

  // Both filters predicted to a stamp, and their innovations for a measurement (fixed-size: on the stack).
  struct Innovation {
    Vector6d x[2];
    Matrix6d P[2];
    Eigen::Vector3d y[2];
    Eigen::Matrix3d S[2];                 // innovation covariance H P H^T + R
    Eigen::LLT<Eigen::Matrix3d> S_llt[2];  // its factorisation, for the NIS and the gain
    double nis[2];
  };

  void initFilter(Filter& f, const Eigen::Vector3d& z) const;
  void initBoth(double stamp_s, const Eigen::Vector3d& z);
  void innovate(double stamp_s, const Eigen::Vector3d& z, Innovation& in) const;
  // Kalman update of f from entry i of in (its prediction, innovation and innovation covariance).
  void update(Filter& f, const Innovation& in, int i) const;
  // Both filters updated (index 0: CV, 1: Ballistic), the other one restarted if it failed the gate, then the
  // model selection.
  void fuse(double stamp_s, const Innovation& in);
  // x, P of filter f propagated by dt (model, gravity input and process noise).
  void propagate(const Filter& f, double dt, Vector6d& x, Matrix6d& P) const;
  void addSample(Filter& f, double nis) const;
  const Filter& selected() const { return model_ == TargetModel::Ballistic ? ball_ : cv_; }

  TargetEstimatorParams p_;
  Filter cv_, ball_;
  TargetModel model_ = TargetModel::None;
  TargetEvent event_ = TargetEvent::Ignored;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  bool pending_ = false;  // a measurement held back by the gate
  double pending_stamp_ = 0;
  bool pending_other_ok_ = false;  // the other filter (established) passed the held-back measurement
  Eigen::Vector3d pending_z_ = Eigen::Vector3d::Zero();
  int updates_ = 0;
  int resets_ = 0;
  int ignored_ = 0;
  int outliers_ = 0;
  int handovers_ = 0;
};

// Image-plane motion of a point target caused by its own motion (camera still). The target at p_c with
// velocity v_c, both in the camera OPTICAL frame (z forward, x right, y down) [m], [m/s]; normalised
// coordinates x = X/Z, y = Y/Z:
//   xdot = (vx - x vz) / Z,  ydot = (vy - y vz) / Z   [1/s]
// (-L_v v_c with L_v the translational block of pointInteraction(): the target moving by v_c looks like the
// camera moving by -v_c). Returned as [xdot, ydot, 0], the rate of the IBVS features e_s: the third one (camera
// roll w.r.t. the base) does not depend on the target. Zero for Z <= 0 (no image point).
Eigen::Vector3d targetFeatureRate(const Eigen::Vector3d& p_c, const Eigen::Vector3d& v_c);

}  // namespace sag::vision
