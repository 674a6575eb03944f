<?xml version="1.0"?>
<!-- robot_state_publisher for one simulated mobile Panda: tf of every link from /<robot>/joint_states, with the
     URDF the simulator generates (in /<robot>/robot_description; generated here too, so that it is there
     before robot_state_publisher reads it).

     Arguments:
       robot   the robot's name in the world file (default mobile_panda): namespace and tf prefix. -->
<launch>
  <arg name="robot" default="mobile_panda"/>
  <group ns="$(arg robot)">
    <param name="robot_description" command="rosrun skiros2_examples mobile_panda_urdf $(arg robot)"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher" output="log"/>
  </group>
</launch>
