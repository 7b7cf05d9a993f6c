<?xml version="1.0"?>
<package format="2">
  <name>control_msgs</name>
  <version>1.5.2</version>
  <description>Wire-compatible (md5-identical) subset of ros-controls' control_msgs 1.5.2: the messages and actions of the Baxter action servers (FollowJointTrajectory, GripperCommand, SingleJointPosition, PointHead, JointTrajectoryControllerState). Debian 12 does not package control_msgs.</description>
  <maintainer email="dev@iropro-baxter.org">iropro-baxter developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
