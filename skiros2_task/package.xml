<?xml version="1.0"?>
<package format="3">
  <name>skiros2_task</name>
  <version>1.1.0</version>
  <description>SkiROS2 task manager: PDDL domain and problem generation from the world model, planning with pyperplan.</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>skiros2_msgs</exec_depend>
  <exec_depend>skiros2_common</exec_depend>
  <exec_depend>skiros2_world_model</exec_depend>
  <exec_depend>skiros2_skill</exec_depend>
  <exec_depend>python3-pyperplan-pip</exec_depend>
  <exec_depend>rospkg</exec_depend>
  <test_depend>skiros2_common</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
