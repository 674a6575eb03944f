<?xml version="1.0"?>
<!-- The pybullet simulator (node "sim") and robot_state_publisher for its robot.

     Arguments:
       world              world file (a name in skiros2_examples/worlds, or a path; default pick_place.yaml)
       robot              the robot of the world file (default mobile_panda); robot_state_publisher runs for it
       real_time_factor   1.0 real time; 0 as fast as possible (tests)
       gui                pybullet's window (needs a display; default false)
       enabled_obstacles  obstacles to put in place, e.g. [board] (default: those the world file enables)
       hard_force_limit   N at the wrist above which arm motions stop (default 60) -->
<launch>
  <arg name="world" default="pick_place.yaml"/>
  <arg name="robot" default="mobile_panda"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="gui" default="false"/>
  <arg name="enabled_obstacles" default=""/>
  <arg name="hard_force_limit" default="60.0"/>

  <node name="sim" pkg="skiros2_examples" type="pybullet_sim" output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="hard_force_limit" value="$(arg hard_force_limit)"/>
    <rosparam if="$(eval enabled_obstacles != '')" param="enabled_obstacles" subst_value="true">$(arg enabled_obstacles)</rosparam>
  </node>
  <include file="$(find skiros2_examples)/launch/robot_state.launch">
    <arg name="robot" value="$(arg robot)"/>
  </include>
</launch>
