<?xml version="1.0"?>
<package format="3">
  <name>skiros2_msgs</name>
  <version>1.1.0</version>
  <description>Messages, services and the AssignTask action of SkiROS2 (definitions identical to the original's).</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
