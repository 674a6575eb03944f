"""``skiros2_gui.gui.Skiros``: the original's rqt plugin name (``rqt_gui -s gui.skiros``), all views as tabs."""

from __future__ import annotations

from .plugins import SkirosPluginBase

__all__ = ["Skiros"]


class Skiros(SkirosPluginBase):
    """A general control GUI for SkiROS2: Task, World Model and Logs tabs."""

    TITLE = "SkiROS"

    def make_widget(self):
        from .widgets.main_widget import SkirosWidget

        return SkirosWidget()
