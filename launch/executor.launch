<launch>
  <!-- Closed-loop executor: ~execute_plan (iropro_msgs/ExecutePlan), ~execute_action
       (iropro_msgs/ExecuteAction), ~confirm (std_srvs/SetBool).
       roslaunch iropro_baxter executor.launch library:=/path/iropro.db [world:=perception|ground_truth] -->
  <arg name="library"/>
  <arg name="world" default="perception"/>      <!-- ground_truth: simulator tests/benchmarks only -->
  <arg name="planner" default="auto"/>
  <arg name="planner_timeout" default="10.0"/>
  <node pkg="iropro_baxter" type="executor" name="executor" output="screen">
    <param name="library" value="$(arg library)"/>
    <param name="world" value="$(arg world)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="planner_timeout" value="$(arg planner_timeout)"/>
  </node>
</launch>
