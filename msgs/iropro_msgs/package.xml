<?xml version="1.0"?>
<package format="2">
  <name>iropro_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services of iropro-baxter (landmarks, world state, planning, execution).</description>
  <maintainer email="dev@iropro-baxter.org">iropro-baxter developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
