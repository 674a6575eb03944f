"""SkiROS2 GUI: skill and world-model widgets as rqt plugins, with a standalone host where rqt is absent."""
