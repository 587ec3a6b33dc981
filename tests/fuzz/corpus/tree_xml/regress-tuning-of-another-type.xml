<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <Sequence>
      <WristCircle to="{attempts}"/>
    </Sequence>
  </BehaviorTree>
</root>
