"""The skill library of the simulated mobile Panda (load it as ``skiros2_examples.sim_skills``).

``compounds`` has what the task manager plans with -- ``drive``, ``pick``, ``place`` implementing the planning
example's descriptions ``Drive``, ``Pick``, ``Place`` (the paper's Listing 1) -- and the reactions of use case B,
``place_or_recover`` and ``put_down_safely``. ``primitives`` has the motions (one driver action each,
``PrimitiveActionClient``), the force monitor and ``locate``. ``world_geometry`` computes poses from the world
model; ``drivers`` shares the ROS connections to the drivers.

A skill manager needs these, the descriptions of ``planning_skills``, and the standard library's
``wm_set_relation`` and ``wm_move_object``
(``launch/pick_place_sim.launch`` lists them)::

    libraries_list: [skiros2_examples.planning_skills, skiros2_examples.sim_skills, skiros2_std_skills]
    skill_list: [drive, pick, place, place_or_recover, put_down_safely, locate, base_move_to, arm_move_above,
                 arm_retreat, arm_move_joints, gripper_open, gripper_close, zero_wrench, monitor_force,
                 wm_set_relation, wm_move_object, task_plan]
"""

SKILLS = ["drive", "pick", "place", "place_or_recover", "put_down_safely", "locate", "base_move_to",
          "arm_move_above", "arm_retreat", "arm_move_joints", "gripper_open", "gripper_close", "zero_wrench",
          "monitor_force", "wm_set_relation", "wm_move_object", "task_plan"]
"""The skill_list a skill manager of a simulated robot loads (with the standard library)."""
