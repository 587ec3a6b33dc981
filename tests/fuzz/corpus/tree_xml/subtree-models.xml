<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Turn" angle="90"/>
      <SubTree ID="Turn"/>
      <SubTree ID="Look" sweep="=" />
      <RetryUntilSuccessful name="Attempts" num_attempts="{attempts}"><SubTree ID="Approach" depth="{stop_depth_m}"/></RetryUntilSuccessful>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Turn"><TurnBase angle_deg="{angle}"/></BehaviorTree>
  <BehaviorTree ID="Look"><LookAtLastSeen sweep_deg="{sweep}"/></BehaviorTree>
  <BehaviorTree ID="Approach"><WalkToObject stop_depth_m="{depth}"/></BehaviorTree>
  <BehaviorTree ID="Unused"><WristCircle to="front"/></BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Turn"><input_port name="angle" default="180"/></SubTree>
    <SubTree ID="Look"><input_port name="sweep" default="30"/></SubTree>
    <SubTree ID="Approach"><input_port name="depth"/></SubTree>
    <Action ID="TurnBase"><input_port name="angle_deg" type="double" default="180">heading change [deg]</input_port></Action>
    <Condition ID="ObjectConfirmed"><input_port name="frames" type="double"/></Condition>
  </TreeNodesModel>
</root>
