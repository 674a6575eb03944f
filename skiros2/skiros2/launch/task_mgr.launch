<?xml version="1.0"?>
<!-- The SkiROS2 task manager: node "tm" (skiros2_task/task_manager_node), action /tm/task_plan (AssignTask).

     Arguments (the original's names):
       deploy           kept for compatibility: the original opened an xterm when false; xterm is not part of
                        this platform, so it has no effect (the node always logs to the screen).
       debug            true: run the node under "python3 -m pdb" (from an interactive terminal).
       verbose          debug-level SkiROS2 log lines.
       planner_timeout  seconds before a planning is stopped (new; default 30).
       workspace_dir    folder of the saved requests (new; "" = $ROS_HOME/skiros2_task): one folder per
                        request with its goal, domain, problem and plan.
       planner          pyperplan (default) or fast-downward (new; optional, see skiros2_task/README.md).
     The node respawns when it dies. -->
<launch>
  <arg name="deploy" default="true"/>
  <arg name="debug" default="false"/>
  <arg name="verbose" default="false"/>
  <arg name="planner_timeout" default="30.0"/>
  <arg name="workspace_dir" default=""/>
  <arg name="planner" default="pyperplan"/>

  <node name="tm" pkg="skiros2_task" type="task_manager_node" respawn="true" output="screen"
        launch-prefix="$(eval 'python3 -m pdb' if arg('debug') else '')">
    <param name="verbose" value="$(arg verbose)"/>
    <param name="planner_timeout" value="$(arg planner_timeout)"/>
    <param name="workspace_dir" value="$(arg workspace_dir)"/>
    <param name="planner" value="$(arg planner)"/>
  </node>
</launch>
