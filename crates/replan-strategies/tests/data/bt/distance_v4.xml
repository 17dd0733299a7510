<!-- fixture: BT.CPP v4, DistanceController around Nav2's planning subtree (not defined here) -->
<root BTCPP_format="4" main_tree_to_execute="Nav">
  <BehaviorTree ID="Nav">
    <PipelineSequence>
      <ControllerSelector selected_controller="{c}" default_controller="FollowPath"/>
      <DistanceController distance="1.0">
        <SubTree ID="PlanWithLookahead" _autoremap="true" goal="{goal}" path="{path}"/>
      </DistanceController>
      <FollowPath path="{path}"/>
    </PipelineSequence>
  </BehaviorTree>
</root>
