<?xml version="1.0"?>
<package format="3">
  <name>skiros2</name>
  <version>1.1.0</version>
  <description>SkiROS2 entry package: launch files of the whole system, the base ontologies, RViz configuration and the set-up, demo and test scripts.</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>skiros2_msgs</exec_depend>
  <exec_depend>skiros2_common</exec_depend>
  <exec_depend>skiros2_world_model</exec_depend>
  <exec_depend>skiros2_skill</exec_depend>
  <exec_depend>skiros2_task</exec_depend>
  <exec_depend>skiros2_gui</exec_depend>
  <exec_depend>skiros2_std_skills</exec_depend>
  <exec_depend>skiros2_std_reasoners</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>skiros2_common</test_depend>
</package>
