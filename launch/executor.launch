<launch>
  <!-- Closed-loop executor: ~execute_plan (iropro_msgs/ExecutePlan), ~execute_action
       (iropro_msgs/ExecuteAction), ~confirm (std_srvs/SetBool), for actionlib clients and scripts.
       The GUI does not need it: it plans and executes in its own process (see iropro.launch).
       roslaunch iropro_baxter executor.launch library:=/path/iropro.db [world:=perception|ground_truth]
       Its parts (robot IO, perception, planner, program executor) come from iropro_baxter/compose.py;
       it has its own planner worker (one Fast Downward process). -->
  <arg name="library"/>
  <!-- perception: the product (scripts/executor, /iropro/detect after a clear-view move).
       ground_truth: TEST BED ONLY, the simulator's ground truth injected as the world source
       (scripts/testbed_executor = iropro_testbed/executor.py); never on a robot. -->
  <arg name="world" default="perception"/>
  <arg name="planner" default="auto"/>
  <arg name="planner_timeout" default="10.0"/>
  <node pkg="iropro_baxter" name="executor" output="screen"
        type="$(eval {'perception': 'executor', 'ground_truth': 'testbed_executor'}.get(world, 'UNKNOWN_world_use_perception_or_ground_truth'))">
    <param name="library" value="$(arg library)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="planner_timeout" value="$(arg planner_timeout)"/>
  </node>
</launch>
