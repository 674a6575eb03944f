"""The SkiROS2 standard skills: wait, world-model primitives, the action-client primitive and task planning."""
