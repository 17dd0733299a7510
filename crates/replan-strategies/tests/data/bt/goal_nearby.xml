<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <PipelineSequence>
      <RateController hz="1.0">
        <ReactiveFallback>
          <Sequence>
            <IsGoalNearby proximity_threshold="4.0" max_robot_pose_search_dist="1.5"/>
            <Inverter>
              <GoalUpdated/>
            </Inverter>
          </Sequence>
          <ComputePathToPose/>
        </ReactiveFallback>
      </RateController>
      <FollowPath/>
    </PipelineSequence>
  </BehaviorTree>
</root>
