<?xml version="1.0"?>
<!-- The SkiROS2 world model server: node "wm" (skiros2_world_model/world_model_server_node).

     Arguments (the original's names):
       deploy          kept for compatibility: the original opened an xterm when false; xterm is not part of
                       this platform, so it has no effect (the node always logs to the screen).
       debug           true: run the node under "python3 -m pdb" (from an interactive terminal).
       gui             true: open the SkiROS2 GUI (node skiros_gui, skiros2_gui's standalone host of the rqt
                       plugins; the original started rqt_gui -s gui.skiros here).
       init_scene      scene file (*.turtle) loaded at start, relative to workspace_dir ("" = empty scene).
       verbose         debug-level SkiROS2 log lines.
       reasoners_pkgs  Python packages whose DiscreteReasoner subclasses are loaded (none found: a warning).
       load_contexts   list of "<context_id> <filename>" files loaded into extra contexts.
       workspace_dir   folder of the user's ontologies and scenes ("" = skiros2/owl); load_and_save stays in it.
       persistent      true: always resume the scene from the journal, across roslaunch runs too.
     The node respawns when it dies; its journal (~journal_dir) restores every acknowledged change. -->
<launch>
  <arg name="deploy" default="true"/>
  <arg name="debug" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="init_scene" default=""/>
  <arg name="verbose" default="true"/>
  <arg name="reasoners_pkgs" default="[skiros2_std_reasoners]"/>
  <arg name="load_contexts" default="[]"/>
  <arg name="workspace_dir" default=""/>
  <arg name="persistent" default="false"/>

  <node name="wm" pkg="skiros2_world_model" type="world_model_server_node" respawn="true" output="screen"
        launch-prefix="$(eval 'python3 -m pdb' if arg('debug') else '')">
    <param name="workspace_dir" value="$(arg workspace_dir)"/>
    <param name="init_scene" value="$(arg init_scene)"/>
    <param name="verbose" value="$(arg verbose)"/>
    <param name="persistent" value="$(arg persistent)"/>
    <rosparam param="reasoners_pkgs" subst_value="true">$(arg reasoners_pkgs)</rosparam>
    <rosparam param="load_contexts" subst_value="true">$(arg load_contexts)</rosparam>
  </node>

  <include if="$(arg gui)" file="$(find skiros2_gui)/launch/skiros_gui.launch"/>
</launch>
