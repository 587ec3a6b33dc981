#include "robot/behavior/sag_nodes.h"

#include "robot/behavior/sag_action.h"

namespace sag::behavior {

void registerSagNodes(Factory& f, SagContext* ctx) {
  registerConditionNodes(f, ctx);
  registerSearchNodes(f, ctx);
  registerApproachNodes(f, ctx);
  registerGraspNodes(f, ctx);
}

}  // namespace sag::behavior
