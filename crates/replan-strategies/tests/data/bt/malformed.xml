<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <PipelineSequence>
      <RateController hz="1.0">
        <ComputePathToPose/>
    </PipelineSequence>
  </BehaviorTree>
</root>
