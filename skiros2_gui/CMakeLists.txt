cmake_minimum_required(VERSION 3.0.2)
project(skiros2_gui)

find_package(catkin REQUIRED)
catkin_python_setup()

catkin_package()

# The standalone host of the rqt plugins: rosrun skiros2_gui skiros_gui [-s NAME]
catkin_install_python(PROGRAMS nodes/skiros_gui
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# rqt finds the plugins through plugin.xml (exported in package.xml); the icons are found through the package
install(FILES plugin.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY resource launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
