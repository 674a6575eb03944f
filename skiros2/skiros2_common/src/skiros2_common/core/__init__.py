"""Plain-Python core of SkiROS2: parameters, elements, conditions, skill descriptions (no rospy)."""
