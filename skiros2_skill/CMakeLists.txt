cmake_minimum_required(VERSION 3.0.2)
project(skiros2_skill)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The skill manager node (rosrun skiros2_skill skill_manager_node __name:=<robot_name>)
# and the skill command-line tool (rosrun skiros2_skill skill --help)
catkin_install_python(PROGRAMS nodes/skill_manager_node scripts/skill
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
