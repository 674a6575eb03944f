"""The part of rqt's ``PluginContext`` the plugins use, for the standalone host."""

from __future__ import annotations

from python_qt_binding.QtCore import QObject, Signal

__all__ = ["HostContext"]


class HostContext(QObject):
    """A plugin's context in the standalone host.

    Args:
        serial_number: the instance number (1 for the first instance of a plugin).
        argv: the plugin's arguments.
    """

    widget_added = Signal(object)
    widget_removed = Signal(object)
    close_requested = Signal()

    def __init__(self, serial_number=1, argv=()):
        super().__init__()
        self._serial = serial_number
        self._argv = list(argv)
        self.widgets = []

    def serial_number(self):
        return self._serial

    def argv(self):
        return list(self._argv)

    def add_widget(self, widget):
        self.widgets.append(widget)
        self.widget_added.emit(widget)

    def remove_widget(self, widget):
        if widget in self.widgets:
            self.widgets.remove(widget)
            self.widget_removed.emit(widget)

    def close_plugin(self):
        self.close_requested.emit()

    def reload_plugin(self):
        """Not offered by the standalone host (restart it)."""

    def add_toolbar(self, toolbar):
        """Toolbars go with the widget in the standalone host."""
