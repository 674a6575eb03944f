"""The skill engine, plain Python (no rospy): processors, the skill tree model, execution on py_trees, grounding,
implementation selection, tasks and the skill manager.

- ``processors``: Serial, SerialStar, Selector, ParallelFf, NoFail, RetryOnFail, decorators ...
- ``skill``: SkillInterface, SkillWrapper, SkillBase, Root, Skill (the import path skill libraries use)
- ``blackboard``: the blackboard rules
- ``grounding``: filling inferred parameters from the world model
- ``instanciator``: SkillInstanciator (libraries, instances, implementation selection)
- ``engine``: SkillBehaviour (a node as a py_trees behaviour) and the start/tick/preempt phases
- ``task``: Task (one tree with its blackboard and preemption: what the skill manager ticks)
- ``ticker``: the supervised thread that ticks a manager's tasks
- ``skill_manager``: SkillManager, the skill manager of one robot (no ROS; ``ros.skill_manager`` serves it), made of
  ``robot_registration`` (its robot in the world model), ``skill_registry`` (libraries, skills, class chain),
  ``task_builder`` (SkillHolders -> task tree) and ``task_table`` (tasks by id, commands, ticking)
- ``skill_holder``: SkillHolder, a skill as clients and the task planner pass it, and its JSON
"""
