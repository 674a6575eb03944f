"""The rqt plugins of the SkiROS2 GUI (exported in ``plugin.xml``): skills, world model, logs.

Each wraps one view; :class:`skiros2_gui.gui.Skiros` is the combined one (all three as tabs). They are
written against rqt's Plugin API (``qt_gui.plugin.Plugin``) and run unchanged in rqt and in the
standalone host (``rosrun skiros2_gui skiros_gui -s NAME``). Every plugin instance keeps its state in the
instance settings rqt (or the host) hands it.
"""

from __future__ import annotations

from .plugin_api import Plugin

__all__ = ["LogsPlugin", "SkillsPlugin", "SkirosPluginBase", "WorldModelPlugin"]


class SkirosPluginBase(Plugin):
    """A plugin showing one widget (``make_widget()``) titled ``TITLE``."""

    TITLE = "SkiROS2"

    def __init__(self, context):
        super().__init__(context)
        self.setObjectName(type(self).__name__)
        self._widget = self.make_widget()
        serial = context.serial_number()
        self._widget.setWindowTitle(self.TITLE + (f" ({serial})" if serial > 1 else ""))
        context.add_widget(self._widget)

    @property
    def widget(self):
        return self._widget

    def make_widget(self):
        raise NotImplementedError

    def shutdown_plugin(self):
        self._widget.shutdown()

    def save_settings(self, plugin_settings, instance_settings):
        self._widget.save_settings(instance_settings)

    def restore_settings(self, plugin_settings, instance_settings):
        self._widget.restore_settings(instance_settings)


class SkillsPlugin(SkirosPluginBase):
    """Skills of every robot, their parameters, Run/Tick once/Pause/Stop, the live task trees."""

    TITLE = "SkiROS2 Skills"

    def make_widget(self):
        from .widgets.skills_view import SkillsView

        return SkillsView()


class WorldModelPlugin(SkirosPluginBase):
    """The scene tree, element properties and relations, scene files."""

    TITLE = "SkiROS2 World Model"

    def make_widget(self):
        from .widgets.world_model_view import WorldModelView

        return WorldModelView()


class LogsPlugin(SkirosPluginBase):
    """The progress log, saved task logs and their replay."""

    TITLE = "SkiROS2 Logs"

    def make_widget(self):
        from .widgets.logs_view import LogsView

        return LogsView()
