<?xml version="1.0"?>
<package format="3">
  <name>skiros2_common</name>
  <version>1.1.0</version>
  <description>The shared SkiROS2 library: parameters, properties, world elements, conditions, the skill description and primitive base, serialization and tools.</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>skiros2_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
