<!-- fixture: replan when the path expired or became invalid, checked at 2 Hz -->
<root main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <PipelineSequence>
      <RateController hz="2.0">
        <RecoveryNode number_of_retries="1">
          <Fallback>
            <ReactiveSequence>
              <Inverter>
                <PathExpiringTimer seconds="10" path="{path}"/>
              </Inverter>
              <Inverter>
                <GlobalUpdatedGoal/>
              </Inverter>
              <IsPathValid path="{path}"/>
            </ReactiveSequence>
            <ComputePathToPose goal="{goal}" path="{path}"/>
          </Fallback>
          <ClearEntireCostmap service_name="global_costmap/clear_entirely_global_costmap"/>
        </RecoveryNode>
      </RateController>
      <FollowPath path="{path}"/>
    </PipelineSequence>
  </BehaviorTree>
</root>
