<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <RetryUntilSuccessful num_attempts="{stop_depth_m}"><AlwaysSuccess/></RetryUntilSuccessful>
  </BehaviorTree>
</root>
