// libFuzzer target: a behaviour-tree XML, as `sag tree FILE` and `sag run` load it: the BT.CPP v4/v3 loader
// (Tree::fromXml via Factory::createTreeFromText) with every SAG node registered, the outline `sag tree` prints
// and the sag.* tunings `sag run` writes into the blackboard (setSagTunings). The tree is not ticked.
#include <cstddef>
#include <cstdint>

#include "robot/behavior/tree_behaviour.h"
#include "common/config.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sag::fuzz;
  using namespace sag::behavior;
  static const std::string source = "fuzz.xml";
  static const Factory& factory = [] () -> const Factory& {
    static Factory f;
    registerSagNodesForTools(f);
    return f;
  }();
  const std::string xml(reinterpret_cast<const char*>(data), size);
  guarded(
      [&] {
        Tree t = factory.createTreeFromText(xml, source);
        if (t.outline().empty()) report("empty outline", xml);
        setSagTunings(t, SagParams{}, source);
      },
      [&](const std::string& m) { checkRejection(m, {source}); });
  return 0;
}
