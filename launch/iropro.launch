<launch>
  <!-- Top-level iRoPro stack. sim:=true (default) runs baxter_sim in place of the robot;
       sim:=false expects a real Baxter on ROS_MASTER_URI (it publishes the same topics and /tf).
       perception, the planner and the web GUI (web_gui:=false to leave it out) come with it. -->
  <arg name="sim" default="true"/>
  <arg name="scene" default="$(find iropro_baxter)/baxter_sim/scenes/default.yaml"/>
  <arg name="sim_time" default="false"/>
  <arg name="gui" default="false"/>

  <include if="$(arg sim)" file="$(find iropro_baxter)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="sim_time" value="$(arg sim_time)"/>
    <arg name="gui" value="$(arg gui)"/>
  </include>

  <arg name="planner" default="auto"/>
  <include file="$(find iropro_baxter)/launch/planner.launch">
    <arg name="planner" value="$(arg planner)"/>
  </include>

  <arg name="perception" default="true"/>
  <include if="$(arg perception)" file="$(find iropro_baxter)/launch/perception.launch"/>

  <arg name="web_gui" default="true"/>
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8080"/>
  <arg name="robot_meshes" default="light"/>
  <include if="$(arg web_gui)" file="$(find iropro_baxter)/launch/gui.launch">
    <arg name="host" value="$(arg host)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="robot_meshes" value="$(arg robot_meshes)"/>
  </include>
</launch>
