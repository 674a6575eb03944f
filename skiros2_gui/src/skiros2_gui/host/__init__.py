"""The standalone host of the GUI's rqt plugins (``rosrun skiros2_gui skiros_gui``)."""
