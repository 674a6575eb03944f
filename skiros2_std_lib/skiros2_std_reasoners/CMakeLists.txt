cmake_minimum_required(VERSION 3.0.2)
project(skiros2_std_reasoners)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# Every launch file of the package parses and names existing packages and nodes
find_package(roslaunch)
roslaunch_add_file_check(launch)

install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
