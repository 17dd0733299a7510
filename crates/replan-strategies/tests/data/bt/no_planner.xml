<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <PipelineSequence>
      <FollowPath path="{path}"/>
    </PipelineSequence>
  </BehaviorTree>
</root>
