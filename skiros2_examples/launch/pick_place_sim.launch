<?xml version="1.0"?>
<!-- Use cases A and B of the SkiROS2 paper on the pybullet simulator: a mobile Panda picks a cube at workstation A
     and places it in a tray at workstation B, planned by the task manager from a goal.

     Starts the simulator (world worlds/pick_place.yaml) with robot_state_publisher, the world model (scene
     owl/sim/pick_place_scene.turtle), the skill manager of mobile_panda with the simulator's skill library
     (skiros2_examples.sim_skills), the task manager, the stop guard, and the demo runner, which plans the goal,
     runs the plan, checks the result and ends with a line "RESULT: success ..." or "RESULT: failure ...";
     roslaunch then stops everything (the runner is required).

     Arguments:
       goal               the goal (the task manager's syntax; element labels may stand for ids)
       mode               the runner's mode: plan (use case A), recover (use case B: a failed place puts the
                          cube in the safe tray), stop (use case B: the task is stopped while the robot holds the
                          cube; the stop guard puts it down in the safe tray)
       obstacle           true: a board over tray_b, in the way of placing (use case B; default false)
       gui                true: RViz (robot model, tf, world-model markers) and the pybullet window
       runner             false: no runner (the system stays up; start skills yourself)
       real_time_factor   the simulator's speed: 1.0 real time, 0 as fast as it can
       robot_name, world, init_scene, verbose -->
<launch>
  <arg name="goal" default="(skiros:contain tray_b cube_red)"/>
  <arg name="mode" default="plan"/>
  <arg name="obstacle" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="runner" default="true"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="robot_name" default="mobile_panda"/>
  <arg name="world" default="pick_place.yaml"/>
  <arg name="init_scene" default="sim/pick_place_scene.turtle"/>
  <arg name="verbose" default="false"/>
  <arg name="timeout" default="180"/>

  <include file="$(find skiros2_examples)/launch/pybullet_sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="robot" value="$(arg robot_name)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="enabled_obstacles" value="$(eval '[board]' if obstacle else '[]')"/>
  </include>

  <include file="$(find skiros2)/launch/skiros.launch">
    <arg name="workspace_dir" value="$(find skiros2_examples)/owl"/>
    <arg name="init_scene" value="$(arg init_scene)"/>
    <arg name="libraries_list" value="[skiros2_examples.planning_skills, skiros2_examples.sim_skills, skiros2_std_skills]"/>
    <arg name="skill_list" value="[drive, pick, place, place_or_recover, put_down_safely, locate, base_move_to, arm_move_above, arm_retreat, arm_move_joints, gripper_open, gripper_close, zero_wrench, monitor_force, wm_set_relation, wm_move_object, task_plan]"/>
    <arg name="robot_name" value="$(arg robot_name)"/>
    <arg name="robot_ontology_prefix" value="skiros"/>
    <arg name="verbose" value="$(arg verbose)"/>
    <arg name="markers" value="$(arg gui)"/>
    <arg name="task_mgr_on" value="true"/>
  </include>

  <node name="stop_guard" pkg="skiros2_examples" type="stop_guard" output="screen">
    <rosparam param="robots" subst_value="true">[$(arg robot_name)]</rosparam>
  </node>

  <node if="$(arg gui)" name="rviz" pkg="rviz" type="rviz" args="-d $(find skiros2_examples)/config/sim.rviz"/>

  <node if="$(arg runner)" name="pick_place_runner" pkg="skiros2_examples" type="pick_place_runner"
        output="screen" required="true">
    <param name="goal" value="$(arg goal)"/>
    <param name="robot" value="$(arg robot_name)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="timeout" value="$(arg timeout)"/>
  </node>
</launch>
