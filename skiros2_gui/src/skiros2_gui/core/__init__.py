"""Plain-Python models of the GUI (no Qt, no rospy): settings, values, progress, logs, replay, scene, graph."""
