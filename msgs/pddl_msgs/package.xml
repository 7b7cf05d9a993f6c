<?xml version="1.0"?>
<package format="2">
  <name>pddl_msgs</name>
  <version>0.1.14</version>
  <description>Wire-compatible (md5-identical) copy of jsk_planning's pddl_msgs 0.1.14, so clients of the jsk pddl_planner action work with the iropro planner node unchanged.</description>
  <maintainer email="dev@iropro-baxter.org">iropro-baxter developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
