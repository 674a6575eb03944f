"""The plain-Python core of the task planner (no rospy).

- :mod:`.pddl`: the PDDL model (STRIPS + typing) and its serialization, with a reversible name map;
- :mod:`.domain`: the domain from the skills registered in the world model;
- :mod:`.goals`: parsing of the AssignTask goal strings;
- :mod:`.problem`: the problem (objects, initial state, goal) from the world model;
- :mod:`.negation`: negative preconditions and goals compiled into complement predicates;
- :mod:`.planner`: the pyperplan back end in a bounded child process;
- :mod:`.plan_to_task`: the plan as a SkillHolder tree and its JSON.
"""
