<?xml version="1.0"?>
<!-- The world model server (node "wm") hosting the spatial reasoner AauSpatialReasoner, with no scene by default:
     element poses are published on tf and elements with skiros:LinkedToFrameId follow tf frames.

     Arguments:
       init_scene     scene file (*.turtle) loaded at start, relative to workspace_dir ("" = empty scene).
       workspace_dir  folder of the user's ontologies and scenes ("" = skiros2/owl).
       verbose        debug-level SkiROS2 log lines.
       markers        true: also start the RViz interactive-marker server (node "wm_markers",
                      topics /wm_markers/update and /wm_markers/feedback).
-->
<launch>
  <arg name="init_scene" default=""/>
  <arg name="workspace_dir" default=""/>
  <arg name="verbose" default="false"/>
  <arg name="markers" default="false"/>

  <node name="wm" pkg="skiros2_world_model" type="world_model_server_node" respawn="true" output="screen">
    <param name="workspace_dir" value="$(arg workspace_dir)"/>
    <param name="init_scene" value="$(arg init_scene)"/>
    <param name="verbose" value="$(arg verbose)"/>
    <rosparam param="reasoners_pkgs">[skiros2_std_reasoners]</rosparam>
  </node>
  <node if="$(arg markers)" name="wm_markers" pkg="skiros2_world_model" type="marker_server_node"
        respawn="true" output="screen"/>
</launch>
