<!-- 6^9 = 10 million nodes once every SubTree is expanded -->
<root BTCPP_format="4" main_tree_to_execute="T0">
<BehaviorTree ID="T0"><Sequence><SubTree ID="T1"/><SubTree ID="T1"/><SubTree ID="T1"/><SubTree ID="T1"/><SubTree ID="T1"/><SubTree ID="T1"/></Sequence></BehaviorTree>
<BehaviorTree ID="T1"><Sequence><SubTree ID="T2"/><SubTree ID="T2"/><SubTree ID="T2"/><SubTree ID="T2"/><SubTree ID="T2"/><SubTree ID="T2"/></Sequence></BehaviorTree>
<BehaviorTree ID="T2"><Sequence><SubTree ID="T3"/><SubTree ID="T3"/><SubTree ID="T3"/><SubTree ID="T3"/><SubTree ID="T3"/><SubTree ID="T3"/></Sequence></BehaviorTree>
<BehaviorTree ID="T3"><Sequence><SubTree ID="T4"/><SubTree ID="T4"/><SubTree ID="T4"/><SubTree ID="T4"/><SubTree ID="T4"/><SubTree ID="T4"/></Sequence></BehaviorTree>
<BehaviorTree ID="T4"><Sequence><SubTree ID="T5"/><SubTree ID="T5"/><SubTree ID="T5"/><SubTree ID="T5"/><SubTree ID="T5"/><SubTree ID="T5"/></Sequence></BehaviorTree>
<BehaviorTree ID="T5"><Sequence><SubTree ID="T6"/><SubTree ID="T6"/><SubTree ID="T6"/><SubTree ID="T6"/><SubTree ID="T6"/><SubTree ID="T6"/></Sequence></BehaviorTree>
<BehaviorTree ID="T6"><Sequence><SubTree ID="T7"/><SubTree ID="T7"/><SubTree ID="T7"/><SubTree ID="T7"/><SubTree ID="T7"/><SubTree ID="T7"/></Sequence></BehaviorTree>
<BehaviorTree ID="T7"><Sequence><SubTree ID="T8"/><SubTree ID="T8"/><SubTree ID="T8"/><SubTree ID="T8"/><SubTree ID="T8"/><SubTree ID="T8"/></Sequence></BehaviorTree>
<BehaviorTree ID="T8"><Sequence><SubTree ID="T9"/><SubTree ID="T9"/><SubTree ID="T9"/><SubTree ID="T9"/><SubTree ID="T9"/><SubTree ID="T9"/></Sequence></BehaviorTree>
<BehaviorTree ID="T9"><AlwaysSuccess/></BehaviorTree>
</root>
