"""SkiROS2 task manager: PDDL domain and problem generation from the world model, planning with pyperplan."""
