<launch>
  <!-- The Baxter emulator alone: SDK topics, IK services, /tf, /robot_description.
       roslaunch iropro_baxter sim.launch [scene:=FILE] [gui:=true] [sim_time:=true] -->
  <arg name="scene" default="$(find iropro_baxter)/baxter_sim/scenes/default.yaml"/>
  <arg name="gui" default="false"/>            <!-- pybullet's own window -->
  <arg name="sim_time" default="false"/>       <!-- /clock from t = 0, faster than real time -->
  <arg name="rate_factor" default="0.0"/>      <!-- sim_time only: cap on sim/wall speed, 0 = none -->
  <arg name="lease_lead" default="0.04"/>      <!-- sim_time only: max sim s of /clock beyond the slowest client lease -->
  <arg name="lease_grace" default="2.0"/>      <!-- sim_time only: wall s after which a silent lease stops counting -->
  <arg name="lease_await" default=""/>         <!-- sim_time only: a client the clock waits for while it has no lease -->
  <arg name="lease_await_max" default="30.0"/>  <!-- sim_time only: wall s the clock waits for that client, then runs on -->
  <arg name="seed" default="-1"/>
  <arg name="left_gripper" default="electric"/>
  <arg name="right_gripper" default="suction"/>
  <arg name="tf" default="true"/>
  <arg name="kinect" default="true"/>          <!-- emulated Kinect: /camera/* topics, TF, /camera/render -->
  <arg name="kinect_rate" default="2.0"/>      <!-- Hz while subscribed; 0 = only on /camera/render -->
  <arg name="kinect_width" default="640"/>
  <arg name="kinect_height" default="480"/>
  <arg name="kinect_noise" default="false"/>
  <arg name="kinect_seed" default="0"/>
  <arg name="kinect_mount" default="0.189 0.04 0.775 -0.014 0.876 -0.014"/>  <!-- x y z yaw pitch roll -->              <!-- robot_state_publisher on /robot/joint_states -->

  <param name="/use_sim_time" value="$(arg sim_time)"/>
  <param name="/robot_description"
         command="$(find iropro_baxter)/scripts/baxter_urdf --left $(arg left_gripper) --right $(arg right_gripper)"/>

  <node pkg="iropro_baxter" type="baxter_sim" name="baxter_sim" output="screen" required="true">
    <env name="OPENBLAS_NUM_THREADS" value="1"/>  <!-- as perception.launch: small matrices, spinning threads -->
    <param name="scene" value="$(arg scene)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="sim_time" value="$(arg sim_time)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="lease_lead" value="$(arg lease_lead)"/>
    <param name="lease_grace" value="$(arg lease_grace)"/>
    <param name="lease_await" type="str" value="$(arg lease_await)"/>
    <param name="lease_await_max" value="$(arg lease_await_max)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="left_gripper" value="$(arg left_gripper)"/>
    <param name="right_gripper" value="$(arg right_gripper)"/>
    <param name="kinect" value="$(arg kinect)"/>
    <param name="kinect_rate" value="$(arg kinect_rate)"/>
    <param name="kinect_width" value="$(arg kinect_width)"/>
    <param name="kinect_height" value="$(arg kinect_height)"/>
    <param name="kinect_noise" value="$(arg kinect_noise)"/>
    <param name="kinect_seed" value="$(arg kinect_seed)"/>
    <param name="kinect_mount" type="str" value="$(arg kinect_mount)"/>
  </node>

  <!-- action_servers:=true: the Python 3 Baxter action servers beside the simulator (action_servers.launch) -->
  <arg name="action_servers" default="false"/>
  <include if="$(arg action_servers)" file="$(find iropro_baxter)/launch/action_servers.launch"/>

  <node if="$(arg tf)" pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <remap from="joint_states" to="/robot/joint_states"/>
  </node>
</launch>
