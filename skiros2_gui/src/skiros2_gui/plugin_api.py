"""rqt's plugin base class where rqt is installed, and the same interface where it is not.

Plugins of this package subclass :class:`Plugin`. Under rqt it is ``qt_gui.plugin.Plugin``; in the standalone
host (``rosrun skiros2_gui skiros_gui``) it is the class below, with the same constructor and methods:
``__init__(context)``, ``shutdown_plugin()``, ``save_settings(plugin_settings, instance_settings)``,
``restore_settings(plugin_settings, instance_settings)``. The context offers ``add_widget(widget)``,
``remove_widget(widget)``, ``close_plugin()``, ``serial_number()`` and ``argv()`` in both.
"""

from __future__ import annotations

try:
    from qt_gui.plugin import Plugin  # noqa: F401 - re-exported
    RQT = True
except ImportError:
    from python_qt_binding.QtCore import QObject

    RQT = False

    class Plugin(QObject):
        """The interface of ``qt_gui.plugin.Plugin`` (rqt is not installed here)."""

        def __init__(self, context):
            super().__init__(context)
            self.setObjectName("Plugin")

        def shutdown_plugin(self):
            """Stops what the plugin started (called before it is unloaded)."""

        def save_settings(self, plugin_settings, instance_settings):
            """Writes the plugin's state into the settings."""

        def restore_settings(self, plugin_settings, instance_settings):
            """Reads the plugin's state from the settings."""

__all__ = ["RQT", "Plugin"]
