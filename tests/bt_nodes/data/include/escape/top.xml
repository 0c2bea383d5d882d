<?xml version="1.0" encoding="UTF-8"?>
<!-- Includes a file outside its own folder: allowed only with LoadOptions::include_roots. -->
<root BTCPP_format="4" main_tree_to_execute="Top">
  <include path="../shared/library.xml"/>
  <BehaviorTree ID="Top"><SubTree ID="Library"/></BehaviorTree>
</root>
