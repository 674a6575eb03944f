cmake_minimum_required(VERSION 3.0.2)
project(skiros2_task)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

catkin_install_python(PROGRAMS nodes/task_manager_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
