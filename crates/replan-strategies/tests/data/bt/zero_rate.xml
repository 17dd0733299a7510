<root main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <RateController hz="0.0">
      <ComputePathToPose/>
    </RateController>
  </BehaviorTree>
</root>
