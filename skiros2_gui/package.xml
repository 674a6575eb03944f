<?xml version="1.0"?>
<package format="3">
  <name>skiros2_gui</name>
  <version>1.1.0</version>
  <description>SkiROS2 GUI: rqt plugins for skills and tasks, the world model and logs (with a graph view and replay), and a standalone host for them where rqt is absent.</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rospkg</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python_qt_binding</exec_depend>
  <exec_depend>python3-pyqt5.qtsvg</exec_depend>
  <exec_depend>skiros2_msgs</exec_depend>
  <exec_depend>skiros2_common</exec_depend>
  <exec_depend>skiros2_world_model</exec_depend>
  <exec_depend>skiros2_skill</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-qt-pip</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>skiros2_std_skills</test_depend>

  <export>
    <rqt_gui plugin="${prefix}/plugin.xml"/>
  </export>
</package>
