cmake_minimum_required(VERSION 3.0.2)
project(skiros2_examples)

find_package(catkin REQUIRED COMPONENTS message_generation actionlib_msgs geometry_msgs std_msgs)
catkin_python_setup()

# The simulator's actions and services (control_msgs is not available on Debian: these are its own)
add_action_files(FILES MoveArm.action MoveJoints.action Gripper.action)
add_service_files(FILES SetObjectPose.srv)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime actionlib_msgs geometry_msgs std_msgs)

# The simulator node and its tools, and the action example's server (rosrun skiros2_examples <name>)
catkin_install_python(PROGRAMS nodes/pybullet_sim nodes/mobile_panda_urdf nodes/pick_place_runner nodes/stop_guard
  nodes/test_action_server scripts/world_to_scene scripts/scene_picture
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The examples' ontologies and scenes (owl/, the world model's workspace_dir), the simulator's worlds, RViz
# configuration and the launch files
install(DIRECTORY launch owl worlds config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)
  find_package(skiros2_common REQUIRED)
  skiros2_add_pytests(test)
endif()
