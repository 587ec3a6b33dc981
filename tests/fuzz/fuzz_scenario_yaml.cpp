// libFuzzer target: a scenario YAML, as `sag run FILE.yaml` loads it (app::loadScenarioFromText over
// config/defaults.yaml: parsing, the unknown-key check and every key's validation; no MuJoCo model is loaded),
// then the run folder's config.yaml (Config::dump) loaded again. See fuzz_common.h for what is accepted.
#include <cstddef>
#include <cstdint>

#include "scenario_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sag::fuzz;
  static const std::string source = "fuzz.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  guarded([&] { checkReplays(sag::app::loadScenarioFromText(text, source, {}, defaults()), text); },
          [&](const std::string& m) { checkRejection(m, {source, defaultsPath()}); });
  return 0;
}
