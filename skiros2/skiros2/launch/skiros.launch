<?xml version="1.0"?>
<!-- The whole SkiROS2 system: the world model server, a skill manager (one robot) and the map->world transform.

     Arguments (the original's names and defaults, except where noted):
       libraries_list         skill libraries of the skill manager (Python packages), e.g. [skiros2_std_skills].
       skill_list             skills to load (implementation class names), e.g. [wait].
       memory_contexts        "<context_id> <filename>" files loaded into extra world-model contexts.
       robot_ontology_prefix  ontology prefix of the robot individual (default skiros).
       robot_name             the skill manager's node name and the robot individual (default test_robot).
       deploy                 kept for compatibility (the original opened xterms when false): no effect.
       gui                    open the SkiROS2 GUI (skiros2_gui's standalone host, started by
                              world_model_server.launch as in the original); default false (headless).
       verbose, debug         passed to the nodes (debug: python3 -m pdb, from an interactive terminal).
       workspace_dir          folder of the user's ontologies and scenes (default skiros2/owl).
       init_scene             scene file (*.turtle) loaded at start, relative to workspace_dir.
       skill_mgr_on           start the skill manager (default true).
       task_mgr_on            start the task manager (task_mgr.launch: node "tm", action /tm/task_plan; default true).
       tick_rate              ticks per second of the skill manager (new; default 25).
       markers                RViz interactive markers for the world-model elements with a pose, which write
                              dragged poses back to the world model (new; default true). -->
<launch>
  <arg name="libraries_list" default="[]"/>
  <arg name="skill_list" default="[]"/>
  <arg name="memory_contexts" default="[]"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="robot_name" default="test_robot"/>
  <arg name="deploy" default="true"/>
  <arg name="gui" default="false"/>
  <arg name="verbose" default="false"/>
  <arg name="debug" default="false"/>
  <arg name="workspace_dir" default="$(find skiros2)/owl"/>
  <arg name="init_scene" default=""/>
  <arg name="skill_mgr_on" default="true"/>
  <arg name="task_mgr_on" default="true"/>
  <arg name="tick_rate" default="25.0"/>
  <arg name="markers" default="true"/>

  <node pkg="tf2_ros" type="static_transform_publisher" name="map2world" args="0 0 0 0 0 0 1 map world"/>

  <include file="$(find skiros2)/launch/world_model_server.launch">
    <arg name="deploy" value="$(arg deploy)"/>
    <arg name="debug" value="$(arg debug)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="init_scene" value="$(arg init_scene)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="reasoners_pkgs" value="[skiros2_std_reasoners]"/>
    <arg name="load_contexts" value="$(arg memory_contexts)"/>
    <arg name="workspace_dir" value="$(arg workspace_dir)"/>
  </include>

  <include if="$(arg skill_mgr_on)" file="$(find skiros2)/launch/skill_mgr.launch">
    <arg name="deploy" value="$(arg deploy)"/>
    <arg name="debug" value="$(arg debug)"/>
    <arg name="robot_ontology_prefix" value="$(arg robot_ontology_prefix)"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="libraries_list" value="$(arg libraries_list)"/>
    <arg name="skill_list" value="$(arg skill_list)"/>
    <arg name="tick_rate" value="$(arg tick_rate)"/>
  </include>

  <include if="$(arg task_mgr_on)" file="$(find skiros2)/launch/task_mgr.launch">
    <arg name="deploy" value="$(arg deploy)"/>
    <arg name="debug" value="$(arg debug)"/>
    <arg name="verbose" value="$(arg verbose)"/>
  </include>

  <node if="$(arg markers)" name="wm_markers" pkg="skiros2_world_model" type="marker_server_node" respawn="true"
        output="screen"/>
</launch>
