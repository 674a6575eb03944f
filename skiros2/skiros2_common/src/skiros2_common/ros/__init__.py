"""ROS adapters of the SkiROS2 common library: message and JSON (de)serialization."""
