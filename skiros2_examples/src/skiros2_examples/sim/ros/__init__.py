"""The simulator's ROS node: joint states, tf, wrench, clock, action servers and services over the core."""
