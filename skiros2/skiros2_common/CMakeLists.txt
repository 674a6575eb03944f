cmake_minimum_required(VERSION 3.0.2)
project(skiros2_common)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package(CFG_EXTRAS skiros2_common-extras.cmake)

if(CATKIN_ENABLE_TESTING)
  include(cmake/skiros2_common-extras.cmake)
  skiros2_add_pytests(test)
endif()
