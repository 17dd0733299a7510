<root BTCPP_format="4">
  <BehaviorTree ID="OnlyTree">
    <PipelineSequence>
      <SpeedController min_rate="0.2" max_rate="2.0" min_speed="0.1" max_speed="1.5">
        <ComputePathToPose/>
      </SpeedController>
      <FollowPath/>
    </PipelineSequence>
  </BehaviorTree>
</root>
