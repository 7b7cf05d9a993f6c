<launch>
  <!-- Task planner: ~plan service (iropro_msgs/Plan) and the jsk pddl_planner action on /pddl_planner. -->
  <arg name="planner" default="auto"/>          <!-- auto | ff | optimal | ff-external -->
  <arg name="default_timeout" default="10.0"/>
  <arg name="mem_mb" default="2048"/>
  <node pkg="iropro_baxter" type="planner" name="planner" output="screen" required="false">
    <param name="planner" value="$(arg planner)"/>
    <param name="default_timeout" value="$(arg default_timeout)"/>
    <param name="mem_mb" value="$(arg mem_mb)"/>
  </node>
</launch>
