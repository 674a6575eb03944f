"""ROS side of the GUI: the shared Backend (world model, skill managers, progress, commands)."""
