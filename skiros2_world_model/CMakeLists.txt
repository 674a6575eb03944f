cmake_minimum_required(VERSION 3.0.2)
project(skiros2_world_model)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The world model server node (rosrun skiros2_world_model world_model_server_node)
catkin_install_python(PROGRAMS nodes/world_model_server_node DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Every launch file of the package parses and names existing packages and nodes
find_package(roslaunch)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/launch)
  roslaunch_add_file_check(launch)
endif()

# Command-line tools (rosrun skiros2_world_model <tool> --help)
catkin_install_python(PROGRAMS
  scripts/view_scene scripts/simple_query scripts/load_scene scripts/save_scene scripts/edit_scene
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# RViz interactive markers for world-model elements (rosrun skiros2_world_model marker_server_node)
catkin_install_python(PROGRAMS nodes/marker_server_node DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
