"""Examples of the SkiROS2 paper's use cases: a pybullet simulator node, robot and scene descriptions, example skill libraries and launch files."""
