#include "robot/vision/target_estimator.h"

#include <algorithm>
#include <cmath>

namespace sag::vision {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Matrix63d = Eigen::Matrix<double, 6, 3>;
}  // namespace

const char* toString(TargetModel m) {
  switch (m) {
    case TargetModel::None: return "None";
    case TargetModel::ConstantVelocity: return "ConstantVelocity";
    case TargetModel::Ballistic: return "Ballistic";
  }
  return "?";
}

const char* toString(TargetEvent e) {
  switch (e) {
    case TargetEvent::Ignored: return "Ignored";
    case TargetEvent::Initialised: return "Initialised";
    case TargetEvent::Updated: return "Updated";
    case TargetEvent::Deferred: return "Deferred";
    case TargetEvent::Handover: return "Handover";
    case TargetEvent::ReinitGate: return "ReinitGate";
    case TargetEvent::ReinitGap: return "ReinitGap";
  }
  return "?";
}

TargetEstimator::TargetEstimator(const TargetEstimatorParams& p) : p_(p) {
  cv_.sigma_a = p_.accel_noise_cv;
  ball_.sigma_a = p_.accel_noise_ballistic;
  ball_.gravity = true;
}

void TargetEstimator::reset() {
  const TargetEstimatorParams p = p_;
  *this = TargetEstimator(p);
}

int TargetEstimator::filterResets(TargetModel m) const {
  if (m == TargetModel::ConstantVelocity) return cv_.solo_resets;
  if (m == TargetModel::Ballistic) return ball_.solo_resets;
  return 0;
}

double TargetEstimator::nis(TargetModel m) const {
  const Filter* f = m == TargetModel::ConstantVelocity ? &cv_ : m == TargetModel::Ballistic ? &ball_ : nullptr;
  if (!f || f->nis_den <= 0) return kNaN;
  return f->nis_num / f->nis_den;
}

void TargetEstimator::initFilter(Filter& f, const Eigen::Vector3d& z) const {
  f.x.head<3>() = z;
  f.x.tail<3>().setZero();
  f.P.setZero();
  f.P.topLeftCorner<3, 3>().diagonal().setConstant(p_.meas_noise_m * p_.meas_noise_m);
  f.P.bottomRightCorner<3, 3>().diagonal().setConstant(p_.init_speed_sigma * p_.init_speed_sigma);
  f.since_init = 0;
}

void TargetEstimator::initBoth(double stamp_s, const Eigen::Vector3d& z) {
  for (Filter* f : {&cv_, &ball_}) {
    initFilter(*f, z);
    // Fresh evidence: the averages of the previous track do not describe the new one.
    f->nis_num = f->nis_den = 0;
    f->samples = 0;
  }
  model_ = TargetModel::ConstantVelocity;
  last_stamp_ = stamp_s;
  updates_ = 1;
  pending_ = false;
}

void TargetEstimator::propagate(const Filter& f, double dt, Vector6d& x, Matrix6d& P) const {
  // F = [I dt I; 0 I] applied blockwise (the 3 axes share the same 2x2 structure).
  x.head<3>() = f.x.head<3>() + dt * f.x.tail<3>();
  x.tail<3>() = f.x.tail<3>();
  if (f.gravity) {
    x.head<3>() += 0.5 * dt * dt * p_.gravity;
    x.tail<3>() += dt * p_.gravity;
  }
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>().diagonal().setConstant(dt);
  P.noalias() = F * f.P * F.transpose();
  // Q = sigma_a^2 G G^T, G = [dt^2/2; dt] per axis.
  const double s2 = f.sigma_a * f.sigma_a;
  const double qpp = s2 * 0.25 * dt * dt * dt * dt, qpv = s2 * 0.5 * dt * dt * dt, qvv = s2 * dt * dt;
  P.topLeftCorner<3, 3>().diagonal().array() += qpp;
  P.topRightCorner<3, 3>().diagonal().array() += qpv;
  P.bottomLeftCorner<3, 3>().diagonal().array() += qpv;
  P.bottomRightCorner<3, 3>().diagonal().array() += qvv;
}

void TargetEstimator::addSample(Filter& f, double nis) const {
  // Clipped at the gate: one wild innovation counts as "not explained", not as an arbitrarily bad model.
  f.nis_num = p_.nis_forgetting * f.nis_num + std::min(nis, p_.gate_chi2);
  f.nis_den = p_.nis_forgetting * f.nis_den + 1.0;
  ++f.samples;
}

void TargetEstimator::innovate(double stamp_s, const Eigen::Vector3d& z, Innovation& in) const {
  const Filter* f[2] = {&cv_, &ball_};
  const double dt = stamp_s - last_stamp_;
  for (int i = 0; i < 2; ++i) {
    propagate(*f[i], dt, in.x[i], in.P[i]);
    in.y[i] = z - in.x[i].head<3>();
    in.S[i] = in.P[i].topLeftCorner<3, 3>();
    in.S[i].diagonal().array() += p_.meas_noise_m * p_.meas_noise_m;
    in.S_llt[i].compute(in.S[i]);
    in.nis[i] = in.y[i].dot(in.S_llt[i].solve(in.y[i]));
    if (!std::isfinite(in.nis[i])) in.nis[i] = std::numeric_limits<double>::infinity();
  }
}

void TargetEstimator::update(Filter& f, const Innovation& in, int i) const {
  const Vector6d& x = in.x[i];
  const Matrix6d& P = in.P[i];
  // K = P H^T S^-1 (P H^T = left 3 columns of P); Joseph form keeps P symmetric and positive.
  const Matrix63d PHt = P.leftCols<3>();
  const Matrix63d K = in.S_llt[i].solve(PHt.transpose()).transpose();
  f.x = x + K * in.y[i];
  Matrix6d IKH = Matrix6d::Identity();
  IKH.leftCols<3>() -= K;
  Matrix6d Pn;
  Pn.noalias() = IKH * P * IKH.transpose();
  Pn.noalias() += (p_.meas_noise_m * p_.meas_noise_m) * K * K.transpose();
  f.P = 0.5 * (Pn + Pn.transpose());
}

void TargetEstimator::fuse(double stamp_s, const Innovation& in) {
  Filter* f[2] = {&cv_, &ball_};
  // The selected filter first (its caller has gated it), then the other, which may copy its result.
  const int sel = model_ == TargetModel::Ballistic ? 1 : 0;
  for (int i : {sel, 1 - sel}) {
    Filter& fi = *f[i];
    if (i != sel && in.nis[i] > p_.gate_chi2) {
      // Only this model lost the object: restart it from the selected filter's estimate (not from scratch: a
      // fresh filter, velocity std init_speed_sigma, would pass anything for a few frames and look good), and
      // remember the failure in its average.
      const Filter& s = *f[sel];
      fi.x = s.x;
      fi.P = s.P;
      fi.since_init = s.since_init;
      addSample(fi, in.nis[i]);
      ++fi.solo_resets;
      continue;
    }
    update(fi, in, i);
    // The first update after an initialisation fits a velocity to two points for either model: no evidence.
    if (fi.since_init > 0) addSample(fi, in.nis[i]);
    ++fi.since_init;
  }
  last_stamp_ = stamp_s;
  ++updates_;

  // Model selection with hysteresis.
  const int cur = model_ == TargetModel::Ballistic ? 1 : 0, oth = 1 - cur;
  if (f[cur]->samples >= p_.min_updates && f[oth]->samples >= p_.min_updates &&
      f[oth]->nis_num / f[oth]->nis_den * p_.switch_ratio < f[cur]->nis_num / f[cur]->nis_den)
    model_ = cur == 0 ? TargetModel::Ballistic : TargetModel::ConstantVelocity;
}

bool TargetEstimator::onMeasurement(double stamp_s, const Eigen::Vector3d& z) {
  if (!std::isfinite(stamp_s) || !z.allFinite() ||
      (model_ != TargetModel::None && stamp_s <= (pending_ ? pending_stamp_ : last_stamp_))) {
    ++ignored_;
    event_ = TargetEvent::Ignored;
    return false;
  }
  if (model_ == TargetModel::None) {
    initBoth(stamp_s, z);
    event_ = TargetEvent::Initialised;
    return true;
  }
  if (stamp_s - last_stamp_ > p_.max_gap_s) {
    // The velocity is too stale to bridge the gap: start over (a held-back candidate goes too).
    initBoth(stamp_s, z);
    ++resets_;
    event_ = TargetEvent::ReinitGap;
    return true;
  }

  Innovation in;
  innovate(stamp_s, z, in);
  const int sel = model_ == TargetModel::Ballistic ? 1 : 0;
  if (in.nis[sel] <= p_.gate_chi2) {
    if (pending_) ++outliers_;  // the track goes on: the held-back measurement was an outlier
    pending_ = false;
    fuse(stamp_s, in);
    event_ = TargetEvent::Updated;
    return true;
  }
  const int oth = 1 - sel;
  const Filter& other = oth == 1 ? ball_ : cv_;
  const Filter& current = oth == 1 ? cv_ : ball_;
  // The other filter's word counts once it has its own evidence (a filter re-initialised moments ago, velocity
  // std init_speed_sigma, passes almost anything), or as much as the selected one (after a joint
  // re-initialisation both are equally young: only the model differs).
  const bool other_ok = in.nis[oth] <= p_.gate_chi2 &&
                        (other.since_init >= p_.handover_updates || other.since_init >= current.since_init);
  if (!pending_) {
    // The selected model does not explain this measurement: hold it back until the next one confirms it.
    pending_ = true;
    pending_stamp_ = stamp_s;
    pending_z_ = z;
    pending_other_ok_ = other_ok;
    event_ = TargetEvent::Deferred;
    return true;
  }
  pending_ = false;
  if (other_ok) {
    // Two in a row the selected model cannot explain, the second explained by the other one: it takes over
    // (the failed filter restarts from it in fuse()). The first is fused too if the other one explained it.
    model_ = sel == 0 ? TargetModel::Ballistic : TargetModel::ConstantVelocity;
    if (pending_other_ok_) {
      innovate(pending_stamp_, pending_z_, in);
      fuse(pending_stamp_, in);
      innovate(stamp_s, z, in);
    }
    fuse(stamp_s, in);
    ++handovers_;
    event_ = TargetEvent::Handover;
    return true;
  }
  // Two in a row neither model explains: the object was caught, thrown or re-found elsewhere. Restart on the
  // first, fuse the second.
  initBoth(pending_stamp_, pending_z_);
  ++resets_;
  event_ = TargetEvent::ReinitGate;
  innovate(stamp_s, z, in);
  if (in.nis[0] > p_.gate_chi2) {
    // Even the fresh filters cannot reach it: it becomes the next candidate.
    pending_ = true;
    pending_stamp_ = stamp_s;
    pending_z_ = z;
    pending_other_ok_ = false;
    return true;
  }
  fuse(stamp_s, in);
  return true;
}

TargetPrediction TargetEstimator::predict(double t) const {
  TargetPrediction out;
  out.model = model_;
  if (model_ == TargetModel::None) return out;
  const double dt = t - last_stamp_;
  out.age_s = dt;
  if (!(dt >= 0 && dt <= p_.max_predict_s)) return out;  // also rejects a NaN t
  Vector6d x;
  Matrix6d P;
  propagate(selected(), dt, x, P);
  out.valid = true;
  out.p = x.head<3>();
  out.v = x.tail<3>();
  out.cov_p = P.topLeftCorner<3, 3>();
  out.cov_v = P.bottomRightCorner<3, 3>();
  return out;
}

Eigen::Vector3d targetFeatureRate(const Eigen::Vector3d& p_c, const Eigen::Vector3d& v_c) {
  const double Z = p_c.z();
  if (!(Z > 0)) return Eigen::Vector3d::Zero();
  const double x = p_c.x() / Z, y = p_c.y() / Z;
  return {(v_c.x() - x * v_c.z()) / Z, (v_c.y() - y * v_c.z()) / Z, 0.0};
}

}  // namespace sag::vision
