<?xml version="1.0"?>
<!-- A SkiROS2 skill manager: node "$(arg robot_name)" (skiros2_skill/skill_manager_node), one per robot.

     Arguments (the original's names):
       deploy                kept for compatibility: the original opened an xterm when false; xterm is not part of
                             this platform, so it has no effect (the node always logs to the screen).
       debug                 true: run the node under "python3 -m pdb" (from an interactive terminal).
       robot_ontology_prefix ontology prefix of the robot individual (robot = <prefix>:<robot_name>; "" = skiros).
       robot_name            the node name, and the name of the robot individual (its template in the ontology).
                             The original's default is ""; a node needs a name, so it is test_robot here.
       verbose               log every loaded library and skill, and debug-level SkiROS2 lines.
       libraries_list        Python packages of skill libraries, e.g. [skiros2_std_skills, my_skills].
       skill_list            implementations to load (class names), e.g. [wait, wm_set_relation].
       tick_rate             ticks per second of the task trees (default 25).
     The node respawns when it dies. Services ~get_skills, ~command; topics ~monitor, ~tick_rate, ~set_debug. -->
<launch>
  <arg name="deploy" default="true"/>
  <arg name="debug" default="false"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="robot_name" default="test_robot"/>
  <arg name="verbose" default="false"/>
  <arg name="libraries_list" default="[]"/>
  <arg name="skill_list" default="[]"/>
  <arg name="tick_rate" default="25.0"/>

  <node if="$(arg debug)" name="$(arg robot_name)" pkg="skiros2_skill" type="skill_manager_node" respawn="true"
        output="screen" launch-prefix="python3 -m pdb">
    <param name="prefix" value="$(arg robot_ontology_prefix)"/>
    <param name="verbose" value="$(arg verbose)"/>
    <param name="tick_rate" value="$(arg tick_rate)"/>
    <rosparam param="libraries_list" subst_value="true">$(arg libraries_list)</rosparam>
    <rosparam param="skill_list" subst_value="true">$(arg skill_list)</rosparam>
  </node>
  <node unless="$(arg debug)" name="$(arg robot_name)" pkg="skiros2_skill" type="skill_manager_node"
        respawn="true" output="screen">
    <param name="prefix" value="$(arg robot_ontology_prefix)"/>
    <param name="verbose" value="$(arg verbose)"/>
    <param name="tick_rate" value="$(arg tick_rate)"/>
    <rosparam param="libraries_list" subst_value="true">$(arg libraries_list)</rosparam>
    <rosparam param="skill_list" subst_value="true">$(arg skill_list)</rosparam>
  </node>
</launch>
