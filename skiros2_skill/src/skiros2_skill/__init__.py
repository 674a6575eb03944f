"""SkiROS2 skills: extended behavior trees on py_trees, the skill manager node and its client interfaces."""
