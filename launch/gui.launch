<launch>
  <!-- The iRoPro web GUI (Viser). Open http://HOST:PORT in a browser.
       roslaunch iropro_baxter gui.launch [host:=127.0.0.1] [port:=8080] [library:=$ROS_HOME/iropro/library.db (else ~/.ros/...)] [token:=...]
       host other than 127.0.0.1 makes the robot controllable from other machines: the page then needs
       an access token (token:=..., else a random one), printed in the URL at start. -->
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8080"/>
  <arg name="library" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/iropro/library.db')"/>
  <arg name="token" default=""/>
  <arg name="left_gripper" default="electric"/>
  <arg name="right_gripper" default="suction"/>
  <!-- light: Baxter drawn with its collision meshes (fast without a GPU); full: its visual meshes -->
  <arg name="robot_meshes" default="light"/>
  <node pkg="iropro_baxter" type="gui" name="iropro_gui" output="screen" required="false">
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="library" value="$(arg library)"/>
    <param name="token" value="$(arg token)"/>
    <param name="left_gripper" value="$(arg left_gripper)"/>
    <param name="right_gripper" value="$(arg right_gripper)"/>
    <param name="robot_meshes" value="$(arg robot_meshes)"/>
  </node>
</launch>
