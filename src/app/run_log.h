// RunLog: log.csv of a run, one row per logging tick. SI units; world frame unless the column names the
// horizontal frame (_hf), the trunk (_base) or pixels (_px). NaN where a quantity does not exist (no detection).
#pragma once

#include <fstream>
#include <string>

#include "app/scenario_controller.h"
#include "model/robot_model.h"
#include "sim/world.h"

namespace sag::app {

class RunLog {
 public:
  explicit RunLog(const std::string& path);  // writes the header
  void row(const sim::Measurements& meas, const RobotModel& model, const ScenarioController& controller,
           const ActuatorVector& applied);
  void close() { out_.close(); }

 private:
  std::ofstream out_;
};

}  // namespace sag::app
