"""Examples of the SkiROS2 paper's use cases (skill library ``skiros2_examples``).

Holds :mod:`.planning_skills`, the planning example's Locate/Drive/Pick/Place descriptions and their fake
implementations (launch file ``planning_example.launch``). The pybullet simulator and the other use cases are
still to come.
"""
