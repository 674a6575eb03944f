"""Qt widgets of the SkiROS2 GUI (python_qt_binding): tabs, views, dialogs."""
