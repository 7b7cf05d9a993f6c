<launch>
  <!-- Top-level iRoPro stack. sim:=true (default) runs baxter_sim in place of the robot;
       sim:=false expects a real Baxter on ROS_MASTER_URI (it publishes the same topics and /tf).
       Perception and the web GUI (web_gui:=false to leave it out) come with it.

       Planning and execution: the GUI plans and executes IN ITS OWN PROCESS (it needs the
       planner's full diagnosis objects and a STOP that halts the arm at once), with the parts
       built by iropro_baxter/compose.py. So the planner and executor nodes are NOT started by
       default: one Fast Downward worker per stack. Start them for jsk/actionlib clients
       (iRoPro's pddl_planner clients, scripts using ExecutePlan/ExecuteAction):
         roslaunch iropro_baxter iropro.launch planner_node:=true executor_node:=true
       Each node then has its own planner worker (they build their parts through compose.py too). -->
  <arg name="sim" default="true"/>
  <arg name="scene" default="$(find iropro_baxter)/baxter_sim/scenes/default.yaml"/>
  <arg name="sim_time" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="library" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/iropro/library.db')"/>

  <include if="$(arg sim)" file="$(find iropro_baxter)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="sim_time" value="$(arg sim_time)"/>
    <arg name="gui" value="$(arg gui)"/>
  </include>

  <arg name="planner" default="auto"/>          <!-- default planner mode of the optional nodes -->
  <arg name="planner_node" default="false"/>    <!-- /planner/plan and the jsk /pddl_planner action -->
  <include if="$(arg planner_node)" file="$(find iropro_baxter)/launch/planner.launch">
    <arg name="planner" value="$(arg planner)"/>
  </include>
  <arg name="executor_node" default="false"/>   <!-- /executor/execute_plan, /executor/execute_action -->
  <include if="$(arg executor_node)" file="$(find iropro_baxter)/launch/executor.launch">
    <arg name="library" value="$(arg library)"/>
    <arg name="planner" value="$(arg planner)"/>
  </include>

  <!-- action_servers:=true: the Python 3 Baxter action servers (follow_joint_trajectory, gripper_action,
       head_action) for MoveIt / iRoPro / baxter_examples clients; with sim:=false they serve the real robot -->
  <arg name="action_servers" default="false"/>
  <include if="$(arg action_servers)" file="$(find iropro_baxter)/launch/action_servers.launch"/>

  <!-- rviz:=true: robot model, TF, the Kinect cloud and the perception's landmark markers (launch/iropro.rviz) -->
  <arg name="rviz" default="false"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find iropro_baxter)/launch/iropro.rviz"/>

  <arg name="perception" default="true"/>
  <include if="$(arg perception)" file="$(find iropro_baxter)/launch/perception.launch"/>

  <arg name="web_gui" default="true"/>
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8080"/>
  <arg name="robot_meshes" default="light"/>
  <arg name="token" default=""/>  <!-- access token when host is not loopback (default: random, printed) -->
  <include if="$(arg web_gui)" file="$(find iropro_baxter)/launch/gui.launch">
    <arg name="host" value="$(arg host)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="library" value="$(arg library)"/>
    <arg name="robot_meshes" value="$(arg robot_meshes)"/>
    <arg name="token" value="$(arg token)"/>
  </include>
</launch>
