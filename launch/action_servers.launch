<launch>
  <!-- The Baxter action servers (Python 3, upstream names, parameters and behaviour), beside a
       real robot or baxter_sim:
         /robot/limb/{left,right}/follow_joint_trajectory   control_msgs/FollowJointTrajectory
         /robot/end_effector/{left,right}_gripper/gripper_action   control_msgs/GripperCommand
         /robot/head/head_action                             control_msgs/SingleJointPosition
       roslaunch iropro_baxter action_servers.launch [mode:=position|velocity] [limb:=left] ...
       Tolerances and gains: private parameters of the trajectory node (see the README), e.g.
         rosparam set /rsdk_position_w_id_joint_trajectory_action_server/left_s0_goal 0.02 -->
  <arg name="limb" default="both"/>                 <!-- both | left | right -->
  <arg name="mode" default="position_w_id"/>        <!-- position_w_id | position | velocity -->
  <arg name="rate" default="100.0"/>                <!-- Hz of the trajectory set-points -->
  <arg name="interpolation" default="bezier"/>      <!-- bezier | bezier_with_velocity | minjerk -->
  <arg name="trajectory" default="true"/>
  <arg name="gripper" default="both"/>              <!-- both | left | right -->
  <arg name="grippers" default="true"/>
  <arg name="head" default="true"/>

  <node if="$(arg trajectory)" pkg="iropro_baxter" type="joint_trajectory_action_server"
        name="rsdk_$(arg mode)_joint_trajectory_action_server" output="screen">
    <param name="limb" value="$(arg limb)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="interpolation" value="$(arg interpolation)"/>
  </node>
  <node if="$(arg grippers)" pkg="iropro_baxter" type="gripper_action_server"
        name="rsdk_gripper_action_server" output="screen">
    <param name="gripper" value="$(arg gripper)"/>
  </node>
  <node if="$(arg head)" pkg="iropro_baxter" type="head_action_server"
        name="rsdk_head_action_server" output="screen"/>
</launch>
