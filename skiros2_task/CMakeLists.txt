cmake_minimum_required(VERSION 3.0.2)
project(skiros2_task)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The task manager node (rosrun skiros2_task task_manager_node __name:=tm)
# and the plan command-line tool (rosrun skiros2_task plan --help)
catkin_install_python(PROGRAMS nodes/task_manager_node scripts/plan
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
