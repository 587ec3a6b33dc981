// ExperimentMetrics: what the paper's Sec. V experiments measure, from the TickRecord (people, pushes, throws):
//   disturbance (V-A): per push the spring's peak force, the forearm's displacement and the time until the
//                      target is centred again (|(x, y)| < recenter_err) after the hand lets go;
//   throw (V-C):       the delivered frames whose capture time lies in a flight, with and without the bottle
//                      detected, and the feature error over them; what happened to the bottle (caught, dropped,
//                      handed over).
// Evaluation only (ground truth from the simulator); never read by the controllers.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "app/tick_record.h"

namespace sag::app {

struct ExperimentMetricsParams {
  double recenter_err = 0.02;        // |(x, y)| below this: centred again [-]
  double max_recenter_time_s = 1.5;  // the "recentred" check
};

class ExperimentMetrics {
 public:
  explicit ExperimentMetrics(const ExperimentMetricsParams& p = {}) : p_(p) {}
  void onTick(const TickRecord& r);   // every tick
  void onFrame(const TickRecord& r);  // a tick where perception processed a delivered frame
  // Writes the metrics (only those the run has data for) and the "recentred" check when asked for.
  void finish(double t_end, bool want_recentred, nlohmann::json& m, nlohmann::json& checks) const;

 private:
  struct PushStats {
    double attach_s = NAN, release_s = NAN, recenter_s = NAN;
    Eigen::Vector3d point0 = Eigen::Vector3d::Zero();  // the robot point when the spring attached
    double max_force = 0, max_disp = 0;
  };
  struct Flight {
    double start_s = NAN, end_s = NAN;  // release, catch / landing (end NaN: still flying at the end)
  };
  struct Frame {
    double stamp_s;
    bool detected;
    double err;  // |(x, y)| of the servo's features (NaN when not servoing)
  };
  ExperimentMetricsParams p_;
  std::vector<PushStats> pushes_;
  std::vector<Flight> flights_;
  std::vector<Frame> frames_;
  bool push_on_ = false, flying_ = false;
  double max_force_ = 0;
};

}  // namespace sag::app
