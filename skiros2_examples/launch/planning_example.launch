<?xml version="1.0"?>
<!-- The planning example: the world model with the scene owl/planning_scene.turtle (two boxes, two starters in the
     first), the skill manager of robot test_robot with the fake drive/pick/place skills of
     skiros2_examples.planning_skills and the standard skills, and the task manager.

     Plan and run a goal, e.g. starter2 into the target box:
       rosrun skiros2_skill skill run task_plan Goal="(skiros:contain skiros:LargeBox-80 skiros:Starter-145)"

     Arguments: those of skiros2/launch/skiros.launch that matter here. -->
<launch>
  <arg name="robot_name" default="test_robot"/>
  <arg name="robot_ontology_prefix" default="skiros"/>
  <arg name="init_scene" default="planning_scene.turtle"/>
  <arg name="verbose" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="markers" default="true"/>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="workspace_dir" value="$(find skiros2_examples)/owl"/>
    <arg name="init_scene" value="$(arg init_scene)"/>
    <arg name="libraries_list" value="[skiros2_examples, skiros2_std_skills]"/>
    <arg name="skill_list" value="[drive_fake, pick_fake, place_fake, task_plan, wait, wm_set_relation, wm_move_object]"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="robot_ontology_prefix" value="$(arg robot_ontology_prefix)"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="markers" value="$(arg markers)"/>
    <arg name="task_mgr_on" value="true"/>
  </include>
</launch>
