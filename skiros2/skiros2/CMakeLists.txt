cmake_minimum_required(VERSION 3.0.2)
project(skiros2)

find_package(catkin REQUIRED)

catkin_package()

find_package(roslaunch)
roslaunch_add_file_check(launch)
