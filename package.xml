<?xml version="1.0"?>
<package format="3">
  <name>iropro_baxter</name>
  <version>0.1.0</version>
  <description>
    End-user robot programming for Baxter: teach primitive actions by demonstration, reuse them
    with a task planner. Includes baxter_sim, a pybullet emulator of the Baxter SDK ROS interfaces.
  </description>
  <maintainer email="dev@iropro-baxter.org">iropro-baxter developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>baxter_core_msgs</depend>
  <depend>rospy</depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
</package>
