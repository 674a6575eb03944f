cmake_minimum_required(VERSION 3.0.2)
project(skiros2_world_model)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# Nodes: the world model server and the RViz interactive-marker server;
# command-line tools: rosrun skiros2_world_model <tool> --help
catkin_install_python(PROGRAMS
  nodes/world_model_server_node nodes/marker_server_node
  scripts/view_scene scripts/simple_query scripts/load_scene scripts/save_scene scripts/edit_scene
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
