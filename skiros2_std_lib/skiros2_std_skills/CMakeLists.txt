cmake_minimum_required(VERSION 3.0.2)
project(skiros2_std_skills)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The example action server used by the example skill and the tests (rosrun skiros2_std_skills count_action_server)
catkin_install_python(PROGRAMS scripts/count_action_server DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
