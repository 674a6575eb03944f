<?xml version="1.0"?>
<!-- The follow pose example: poses in the world model, moved and followed by skills, published on tf.

     The world model (with the spatial reasoner, which publishes every pose as a tf frame in "map") and the skill
     manager of robot test_robot with the skills pose_generator, pose_follower_one/two/three_axis,
     pose_circle_mover and follow_pose (skiros2_examples.follow_pose_example):
       rosrun skiros2_skill skill run follow_pose

     Arguments:
       rviz     RViz with the tf frames and the world-model markers (default false: headless; needs the rviz
                package, `apt-get install rviz`).
       markers  RViz interactive markers of the world-model elements (default: as rviz).
       robot_name, robot_ontology_prefix, verbose, gui (of skiros2/launch/skiros.launch). -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="markers" default="$(arg rviz)"/>
  <arg name="robot_name" default="test_robot"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="verbose" default="false"/>
  <arg name="gui" default="false"/>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="libraries_list" value="[skiros2_examples]"/>
    <arg name="skill_list" value="[pose_generator, pose_follower_one_axis, pose_follower_two_axis,
                                   pose_follower_three_axis, pose_circle_mover, follow_pose]"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="robot_ontology_prefix" value="$(arg robot_ontology_prefix)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="task_mgr_on" value="false"/>
    <arg name="markers" value="$(arg markers)"/>
  </include>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find skiros2)/rviz/skiros.rviz"/>
</launch>
