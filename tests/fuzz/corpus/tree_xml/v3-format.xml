<root main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <SequenceStar name="sag">
      <Parallel name="search" success_threshold="1" failure_threshold="2">
        <Condition ID="ObjectConfirmed" name="seen" frames="3"/>
        <Action ID="WristCircle" name="look" to="A"/>
      </Parallel>
      <SubTree ID="Approach" name="approach" depth="stop_depth_m"/>
      <SubTree ID="Shared" name="shared" __shared_blackboard="true"/>
      <SubTreePlus ID="Turn" angle="90" __autoremap="false"/>
      <Decorator ID="RetryUntilSuccesful" num_attempts="2"><Action ID="EstimateObject" name="grasp"/></Decorator>
    </SequenceStar>
  </BehaviorTree>
  <BehaviorTree ID="Approach"><Action ID="WalkToObject" stop_depth_m="{depth}" timeout_s="60"/></BehaviorTree>
  <BehaviorTree ID="Shared"><Condition ID="ObjectInSight" lost_after_s="{lost_after_s}"/></BehaviorTree>
  <BehaviorTree ID="Turn"><Action ID="TurnBase" angle_deg="{angle}"/></BehaviorTree>
</root>
