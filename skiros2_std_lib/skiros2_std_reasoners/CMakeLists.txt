cmake_minimum_required(VERSION 3.0.2)
project(skiros2_std_reasoners)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
