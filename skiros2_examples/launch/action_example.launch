<?xml version="1.0"?>
<!-- The action example: a ROS action as a skill.

     The node test_action_server (actionlib/TestAction on /test_action_server: counts from the goal up to
     count_to, one feedback per count) and the world model and skill manager of robot test_robot with the skill
     test_action_skill (a PrimitiveActionClient: InputParam is the goal, OutputParam follows the feedback):
       rosrun skiros2_skill skill run test_action_skill InputParam=10

     Arguments: libraries_list, skill_list, debug (the original's), count_to and rate of the server (new),
     robot_name, robot_ontology_prefix, verbose, gui (of skiros2/launch/skiros.launch). -->
<launch>
  <arg name="libraries_list" default="[skiros2_examples]"/>
  <arg name="skill_list" default="[test_action_skill]"/>
  <arg name="debug" default="false"/>
  <arg name="count_to" default="20"/>
  <arg name="rate" default="10.0"/>
  <arg name="robot_name" default="test_robot"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="verbose" default="false"/>
  <arg name="gui" default="false"/>

  <node pkg="skiros2_examples" type="test_action_server" name="as" output="screen">
    <param name="count_to" value="$(arg count_to)"/>
    <param name="rate" value="$(arg rate)"/>
  </node>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="libraries_list" value="$(arg libraries_list)"/>
    <arg name="skill_list" value="$(arg skill_list)"/>
    <arg name="debug" value="$(arg debug)"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="robot_ontology_prefix" value="$(arg robot_ontology_prefix)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="task_mgr_on" value="false"/>
    <arg name="markers" value="false"/>
  </include>
</launch>
