#include "app/experiment_metrics.h"

#include <algorithm>

namespace sag::app {

void ExperimentMetrics::onTick(const TickRecord& r) {
  const PeopleRecord& pr = r.people;
  if (pr.push_on && !push_on_) {
    pushes_.push_back({});
    pushes_.back().attach_s = r.t_s;
    pushes_.back().point0 = pr.push_point;
  }
  if (!pr.push_on && push_on_ && !pushes_.empty()) pushes_.back().release_s = r.t_s;
  push_on_ = pr.push_on;
  if (pr.push_on) {
    PushStats& p = pushes_.back();
    const double f = pr.push_force.norm();
    p.max_force = std::max(p.max_force, f);
    max_force_ = std::max(max_force_, f);
    p.max_disp = std::max(p.max_disp, (pr.push_point - p.point0).norm());
  }
  if (pr.object_in_flight && !flying_) flights_.push_back({r.t_s, NAN});
  if (!pr.object_in_flight && flying_ && !flights_.empty()) flights_.back().end_s = r.t_s;
  flying_ = pr.object_in_flight;
}

void ExperimentMetrics::onFrame(const TickRecord& r) {
  const vision::Detection& d = r.robot.perception.det;
  const double err = r.robot.wbc.servoing && d.valid ? r.robot.wbc.feature_error.head<2>().norm() : NAN;
  // A frame is (stamp, detected, err) for the flights; recentring is judged on the servo's error.
  frames_.push_back({d.stamp_s, d.valid, err});
  for (PushStats& p : pushes_) {
    if (std::isfinite(p.release_s) && std::isnan(p.recenter_s) && d.stamp_s >= p.release_s &&
        std::isfinite(err) && err < p_.recenter_err) {
      p.recenter_s = d.stamp_s - p.release_s;
    }
  }
}

void ExperimentMetrics::finish(double t_end, bool want_recentred, nlohmann::json& m, nlohmann::json& checks) const {
  if (!pushes_.empty()) {
    nlohmann::json per = nlohmann::json::array(), recenter = nlohmann::json::array();
    double max_disp = 0, worst = 0;
    bool all = true;
    for (const PushStats& p : pushes_) {
      const bool released = std::isfinite(p.release_s);
      const bool ok = std::isfinite(p.recenter_s);
      all &= ok && p.recenter_s < p_.max_recenter_time_s;
      worst = std::max(worst, ok ? p.recenter_s : INFINITY);
      max_disp = std::max(max_disp, p.max_disp);
      const nlohmann::json rt = ok ? nlohmann::json(p.recenter_s) : nlohmann::json(nullptr);
      recenter.push_back(rt);
      per.push_back({{"attach_s", p.attach_s},
                     {"release_s", released ? nlohmann::json(p.release_s) : nlohmann::json(nullptr)},
                     {"recenter_time_s", rt},
                     {"max_force_n", p.max_force},
                     {"max_forearm_displacement_m", p.max_disp}});
    }
    m["pushes"] = per;
    m["recenter_time_s"] = recenter;
    m["recenter_time_max_s"] = std::isfinite(worst) ? nlohmann::json(worst) : nlohmann::json(nullptr);
    m["max_forearm_displacement_m"] = max_disp;
    m["max_interaction_force_n"] = max_force_;
    if (want_recentred) checks["recentred"] = all;
  } else if (want_recentred) {
    checks["recentred"] = false;  // asked for, but no push happened
  }
  if (!flights_.empty()) {
    long n = 0, seen = 0, n_err = 0;
    double sq = 0, mx = 0, flight_s = 0;
    for (const Flight& f : flights_) {
      const double end = std::isfinite(f.end_s) ? f.end_s : t_end;
      flight_s += end - f.start_s;
      for (const Frame& fr : frames_) {
        if (fr.stamp_s < f.start_s || fr.stamp_s >= end) continue;
        ++n;
        seen += fr.detected;
        if (std::isfinite(fr.err)) {
          sq += fr.err * fr.err;
          mx = std::max(mx, fr.err);
          ++n_err;
        }
      }
    }
    m["flights"] = static_cast<long>(flights_.size());
    m["flight_time_s"] = flight_s;
    m["flight_frames"] = n;
    m["in_view_fraction_flight"] = n ? nlohmann::json(double(seen) / n) : nlohmann::json(nullptr);
    m["feature_err_max_flight"] = n_err ? nlohmann::json(mx) : nlohmann::json(nullptr);
    m["feature_err_rms_flight"] = n_err ? nlohmann::json(std::sqrt(sq / n_err)) : nlohmann::json(nullptr);
  }
}

}  // namespace sag::app
