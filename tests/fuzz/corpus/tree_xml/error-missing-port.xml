<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <WristCircle/>
  </BehaviorTree>
</root>
