<!-- fixture: BT.CPP v3 generic forms and a SubTree defined in the file; no PipelineSequence -->
<root main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Decorator ID="RateController" hz="4">
      <SubTree ID="Plan"/>
    </Decorator>
  </BehaviorTree>
  <BehaviorTree ID="Plan">
    <Action ID="ComputePathToPose" goal="{goal}"/>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="ComputePathToPose"/>
  </TreeNodesModel>
</root>
