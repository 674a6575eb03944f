cmake_minimum_required(VERSION 3.0.2)
project(skiros2)

find_package(catkin REQUIRED)

catkin_package()

install(DIRECTORY launch owl rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/setup.sh scripts/test.sh scripts/demo.sh scripts/demo.py
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts)

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
