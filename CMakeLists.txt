# Top level of the SkiROS2 catkin workspace: the repository root is the source space.
# catkin is found wherever ROS is installed: a sourced ROS environment (CMAKE_PREFIX_PATH),
# /opt/ros/$ROS_DISTRO, or the system prefix (/usr on Debian, whose ROS needs no setup file).
cmake_minimum_required(VERSION 3.0.2)
project(skiros2_workspace)

set(CATKIN_TOPLEVEL TRUE)
# Tells catkinConfig.cmake to include all of catkin (all.cmake), as catkin's own toplevel.cmake does.
set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin REQUIRED NO_POLICY_SCOPE PATHS $ENV{CMAKE_PREFIX_PATH} /opt/ros/$ENV{ROS_DISTRO} /usr)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)

catkin_workspace()
