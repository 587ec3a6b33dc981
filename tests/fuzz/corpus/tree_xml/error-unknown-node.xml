<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <Sequence>
      <NoSuchNode/>
    </Sequence>
  </BehaviorTree>
</root>
