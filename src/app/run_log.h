// RunLog: log.csv of a run, one row per logging tick. SI units; world frame unless the column names the
// horizontal frame (_hf), the trunk (_base) or pixels (_px). NaN where a quantity does not exist (no detection).
#pragma once

#include <fstream>
#include <string>

#include "app/tick_record.h"

namespace sag::app {

class RunLog {
 public:
  explicit RunLog(const std::string& path);  // writes the header
  void row(const TickRecord& r);
  void close() { out_.close(); }

 private:
  std::ofstream out_;
};

}  // namespace sag::app
