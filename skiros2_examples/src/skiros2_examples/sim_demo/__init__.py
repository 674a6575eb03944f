"""The simulator use cases as runnable programs: the demo runner (``pick_place_runner``: plan a goal, run it on
the simulated robot, check the result in the simulation and in the world model) and the stop guard
(``stop_guard``: a robot stopped while it holds something puts it down safely).
"""
