<?xml version="1.0"?>
<package format="3">
  <name>skiros2_std_reasoners</name>
  <version>1.1.0</version>
  <description>The SkiROS2 standard reasoners: the spatial reasoner (tf publishing and following, Allen interval relations).</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <build_depend>roslaunch</build_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>skiros2_common</exec_depend>
  <exec_depend>skiros2_world_model</exec_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>skiros2_common</test_depend>
</package>
