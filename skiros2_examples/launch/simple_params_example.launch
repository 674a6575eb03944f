<?xml version="1.0"?>
<!-- The simple params example: a producer and a consumer of parameters, sharing them through the blackboard.

     The world model and the skill manager of robot test_robot with the skills trajectory_generator,
     trajectory_consumer and trajectory_coordinator (skiros2_examples.simple_params_example). Run the coordinator
     (producer and consumer in a ParallelFf):
       rosrun skiros2_skill skill run trajectory_coordinator

     Arguments: robot_name, robot_ontology_prefix, verbose, gui (of skiros2/launch/skiros.launch). -->
<launch>
  <arg name="robot_name" default="test_robot"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="verbose" default="false"/>
  <arg name="gui" default="false"/>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="libraries_list" value="[skiros2_examples]"/>
    <arg name="skill_list" value="[trajectory_generator, trajectory_consumer, trajectory_coordinator]"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="robot_ontology_prefix" value="$(arg robot_ontology_prefix)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="task_mgr_on" value="false"/>
    <arg name="markers" value="false"/>
  </include>
</launch>
