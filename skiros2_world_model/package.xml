<?xml version="1.0"?>
<package format="3">
  <name>skiros2_world_model</name>
  <version>1.1.0</version>
  <description>The SkiROS2 world model: an RDF/OWL knowledge graph of ontologies and scene individuals served over ROS, its client interfaces and tools.</description>
  <maintainer email="skiros2@example.org">SkiROS2 developers</maintainer>
  <license>LGPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>interactive_markers</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>skiros2_msgs</exec_depend>
  <exec_depend>skiros2_common</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rdflib</exec_depend>
  <exec_depend>python3-owlrl-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>skiros2_common</test_depend>
</package>
