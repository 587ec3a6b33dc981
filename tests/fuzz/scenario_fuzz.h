// Shared by the scenario YAML and --set fuzz targets: the defaults, and the check that an accepted
// scenario's configuration replays (a run folder's config.yaml is `Config::dump()`, and `sag run DIR/config.yaml`
// loads it again: it must load, to the same configuration).
#pragma once

#include <functional>
#include <string>

#include "app/scenario.h"
#include "fuzz_common.h"
#include "robot/model/robot_model.h"

namespace sag::fuzz {

inline const std::string& defaultsPath() {
  static const std::string p = sagRoot() + "/config/defaults.yaml";
  return p;
}

// config/defaults.yaml, read once (what loadScenario reads at every call).
inline const Config& defaults() {
  static const Config d = Config::loadDefaults(defaultsPath());
  return d;
}

inline void checkReplays(const app::Scenario& s, const std::string& input) {
#ifdef SAG_LIBFUZZER
  // Under libFuzzer, for one accepted input in 4, chosen by its hash (a finding reproduces): the dump and the
  // reload cost three times the load itself. The corpus replay checks every input.
  if (std::hash<std::string>{}(input) % 4 != 0) return;
#else
  (void)input;
#endif
  const std::string dump = s.config.dump();
  const std::string source = "config.yaml";
  std::string again;
  guarded([&] { again = app::loadScenarioFromText(dump, source, {}, defaults()).config.dump(); },
          [&](const std::string& m) {
            report("the dumped configuration of an accepted scenario does not load", m + "\n" + dump);
          });
  if (again != dump) {
    report("the dumped configuration does not load to the same configuration", dump + "\n---\n" + again);
  }
}

}  // namespace sag::fuzz
