"""The skill engine, plain Python (no rospy): processors, the skill tree model, execution on py_trees, grounding,
implementation selection and tasks.

- ``processors``: Serial, SerialStar, Selector, ParallelFf, NoFail, RetryOnFail, decorators ...
- ``skill``: SkillInterface, SkillWrapper, SkillBase, Root, Skill (the import path skill libraries use)
- ``blackboard``: the blackboard rules
- ``grounding``: filling inferred parameters from the world model
- ``instanciator``: SkillInstanciator (libraries, instances, implementation selection)
- ``engine``: SkillBehaviour (a node as a py_trees behaviour) and the start/tick/preempt phases
- ``task``: Task and TaskRunner (what the skill manager ticks)
"""
