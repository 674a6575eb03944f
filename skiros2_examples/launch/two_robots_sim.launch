<?xml version="1.0"?>
<!-- Two robots on one world model and one simulation: mobile_panda moves cube_red from tray_a to tray_b while
     mobile_panda_2 moves cube_blue from tray_c to tray_d, at the same time (world worlds/two_robots.yaml, scene
     owl/sim/two_robots_scene.turtle). One simulator (its drivers namespaced by robot: /mobile_panda/...,
     /mobile_panda_2/...), one world model, two skill managers (nodes /mobile_panda and /mobile_panda_2, the same
     skill library), the task manager, the stop guard for both; the demo runner runs a drive-pick-drive-place
     sequence on each robot at once, checks both cubes and ends with one RESULT line (it is required: roslaunch
     then stops everything).

     Arguments:
       goal_1, goal_2     the robots' goals (one skiros:contain fact each)
       gui                true: RViz and the pybullet window
       runner             false: no runner (the system stays up)
       real_time_factor   1.0 real time, 0 as fast as it can
       verbose -->
<launch>
  <arg name="goal_1" default="(skiros:contain tray_b cube_red)"/>
  <arg name="goal_2" default="(skiros:contain tray_d cube_blue)"/>
  <arg name="gui" default="false"/>
  <arg name="runner" default="true"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="verbose" default="false"/>
  <arg name="timeout" default="180"/>
  <arg name="libraries" value="[skiros2_examples.planning_skills, skiros2_examples.sim_skills, skiros2_std_skills]"/>
  <arg name="skills" value="[drive, pick, place, place_or_recover, put_down_safely, locate, base_move_to, arm_move_above, arm_retreat, arm_move_joints, gripper_open, gripper_close, zero_wrench, monitor_force, wm_set_relation, wm_move_object, task_plan]"/>

  <include file="$(find skiros2_examples)/launch/pybullet_sim.launch">
    <arg name="world" value="two_robots.yaml"/>
    <arg name="robot" value="mobile_panda"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
  </include>
  <include file="$(find skiros2_examples)/launch/robot_state.launch">
    <arg name="robot" value="mobile_panda_2"/>
  </include>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="workspace_dir" value="$(find skiros2_examples)/owl"/>
    <arg name="init_scene" value="sim/two_robots_scene.turtle"/>
    <arg name="libraries_list" value="$(arg libraries)"/>
    <arg name="skill_list" value="$(arg skills)"/>
    <arg name="robot_name" value="mobile_panda"/>
    <arg name="robot_ontology_prefix" value="skiros"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="markers" value="$(arg gui)"/>
    <arg name="task_mgr_on" value="true"/>
  </include>
  <include file="$(find skiros2)/launch/skill_mgr.launch">
    <arg name="robot_name" value="mobile_panda_2"/>
    <arg name="robot_ontology_prefix" value="skiros"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="libraries_list" value="$(arg libraries)"/>
    <arg name="skill_list" value="$(arg skills)"/>
  </include>

  <node name="stop_guard" pkg="skiros2_examples" type="stop_guard" output="screen">
    <rosparam param="robots">[mobile_panda, mobile_panda_2]</rosparam>
  </node>

  <node if="$(arg gui)" name="rviz" pkg="rviz" type="rviz" args="-d $(find skiros2_examples)/config/sim.rviz"/>

  <node if="$(arg runner)" name="pick_place_runner" pkg="skiros2_examples" type="pick_place_runner"
        output="screen" required="true">
    <rosparam param="robots">[mobile_panda, mobile_panda_2]</rosparam>
    <rosparam param="goals" subst_value="true">["$(arg goal_1)", "$(arg goal_2)"]</rosparam>
    <param name="planner" value="sequence"/>
    <param name="timeout" value="$(arg timeout)"/>
  </node>
</launch>
