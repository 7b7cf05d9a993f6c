<?xml version="1.0"?>
<package format="2">
  <name>baxter_core_msgs</name>
  <version>1.2.0</version>
  <description>
    Baxter SDK messages and services, wire-compatible (md5-identical) with Rethink Robotics'
    baxter_core_msgs 1.2.0. Definitions re-typed from the public interface; iropro-baxter ships
    them so that a plain Debian 12 machine can talk to a real Baxter or to baxter_sim.
  </description>
  <maintainer email="dev@iropro-baxter.org">iropro-baxter developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
