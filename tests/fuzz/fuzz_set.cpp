// libFuzzer target: `sag run --set A --set B ...` (one argument per line of the input) on the default scenario
// (config/scenarios/sag-bottle.yaml, what `sag run` runs without a SCENARIO): Config::set's parsing, the
// unknown-key check and the validation of the values set, then the run folder's config.yaml loaded again.
#include <cstddef>
#include <cstdint>

#include "scenario_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sag::fuzz;
  static const std::string scenario = sag::sagRoot() + "/config/scenarios/sag-bottle.yaml";
  static const std::string text = sag::readTextFile(scenario);
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  for (size_t begin = 0; begin < input.size();) {
    size_t end = input.find('\n', begin);
    if (end == std::string::npos) end = input.size();
    if (end > begin) sets.push_back(input.substr(begin, end - begin));
    begin = end + 1;
  }
  guarded([&] { checkReplays(sag::app::loadScenarioFromText(text, scenario, sets, defaults()), input); },
          [&](const std::string& m) { checkRejection(m, {scenario, defaultsPath()}, true); });
  return 0;
}
