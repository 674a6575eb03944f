cmake_minimum_required(VERSION 3.0.2)
project(skiros2_examples)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The action example's server (rosrun skiros2_examples test_action_server)
catkin_install_python(PROGRAMS nodes/test_action_server DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The example's ontologies and scenes (owl/, the world model's workspace_dir) and its launch files
install(DIRECTORY launch owl DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
