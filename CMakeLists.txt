# For users who build inside a catkin workspace (Noetic). The plain-checkout path is `make`.
cmake_minimum_required(VERSION 3.0.2)
project(iropro_baxter)
find_package(catkin REQUIRED COMPONENTS rospy baxter_core_msgs)
catkin_python_setup()
catkin_package(CATKIN_DEPENDS rospy baxter_core_msgs)
file(GLOB NODE_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
