"""A skill library for the skill manager's integration tests and benchmark, loaded by child skill manager nodes
(its folder is put on their PYTHONPATH). Written as a library for the original SkiROS2 would be."""
