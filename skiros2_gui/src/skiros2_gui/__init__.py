"""The SkiROS2 GUI: rqt plugins (``skiros2_gui.gui.Skiros`` and the single views of ``skiros2_gui.plugins``) and
a standalone host for them (``rosrun skiros2_gui skiros_gui``). See the package README."""
