<!-- fixture: BT.CPP v3, RateController around ComputePathToPose beside FollowPath -->
<root main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <RecoveryNode number_of_retries="3">
      <PipelineSequence>
        <PlannerSelector selected_planner="{p}" default_planner="GridBased"/>
        <RateController hz="2.5">
          <ComputePathToPose goal="{goal}" path="{path}"/>
        </RateController>
        <FollowPath path="{path}"/>
      </PipelineSequence>
      <Wait wait_duration="1"/>
    </RecoveryNode>
  </BehaviorTree>
</root>
