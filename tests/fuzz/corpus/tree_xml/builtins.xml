<root BTCPP_format="4" main_tree_to_execute="All">
  <BehaviorTree ID="All">
    <Sequence name="all">
      <SequenceWithMemory><AlwaysSuccess/><StartTrot/></SequenceWithMemory>
      <ReactiveSequence><ObjectInSight lost_after_s="0.5"/><WalkIntoReach timeout_s="40"/></ReactiveSequence>
      <Fallback><ObjectConfirmed/><AlwaysFailure/></Fallback>
      <ReactiveFallback><ObjectInGripper/><WaitForObject timeout_s="3"/></ReactiveFallback>
      <Parallel success_count="-1" failure_count="1"><ArmToSearchHome/><StopTrot/></Parallel>
      <Inverter><AlwaysFailure/></Inverter>
      <ForceSuccess><EndEffectorScan side="B"/></ForceSuccess>
      <ForceFailure><LookAtLastSeen sweep_deg="35"/></ForceFailure>
      <KeepRunningUntilFailure><AlwaysFailure/></KeepRunningUntilFailure>
      <RetryUntilSuccessful num_attempts="-1"><LiftObject/></RetryUntilSuccessful>
      <Repeat num_cycles="3"><ReleaseAndBackOff/></Repeat>
      <Timeout msec="1500"><HoldObject duration_s="2"/></Timeout>
      <SubTree ID="Inner" name="inner" frames="{confirm_frames}" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Inner">
    <Sequence><ObjectConfirmed frames="{frames}"/><TurnBase angle_deg="180" _description="turn"/></Sequence>
  </BehaviorTree>
</root>
