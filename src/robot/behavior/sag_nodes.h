// The SAG behaviour-tree nodes (paper, Sec. III; the tree itself is config/trees/sag.xml). Each node only
// wraps a condition on the perception or the motion generation of one step of a phase (sag_motion.h); the
// order of the steps, the retries and the reactions to a lost object live in the XML.
//
//   Conditions: ObjectConfirmed(frames), ObjectInSight(lost_after_s, occluded_s), ObjectInGripper;
//               WaitForObject(timeout_s)
//   Search:     ArmToSearchHome, WristCircle(to = A | B | front), EndEffectorScan(side = A | B),
//               TurnBase(angle_deg), LookAtLastSeen(sweep_deg), WalkToVantage(timeout_s) (beyond the paper)
//   Approach:   WristToCrossing(timeout_s), TurnToObject(timeout_s, crossing out),
//               FollowPath(timeout_s, lost_s) (beyond the paper), WalkToObject(crossing, stop_depth_m, timeout_s)
//   Grasp:      WalkIntoReach(timeout_s), EstimateObject(object out), PlaceBase(object), Settle,
//               LeanTrunk(object, object_hf out), ReachPreGrasp(object_hf), DescendToGrasp(object_hf),
//               CloseGripper, LiftObject, ReleaseAndBackOff(event), HoldObject(duration_s)
//   Gait:       StartTrot, StopTrot
// Every node reads the tick from and writes its References into the shared SagContext.
#pragma once

#include "robot/behavior/bt.h"
#include "robot/behavior/sag_context.h"

namespace sag::behavior {

// Registers every SAG node of the list above (they all keep a pointer to ctx).
void registerSagNodes(Factory& f, SagContext* ctx);

}  // namespace sag::behavior
