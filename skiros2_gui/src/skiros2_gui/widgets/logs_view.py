"""The Logs view (being written: for now it shows what the GUI is connected to)."""

from __future__ import annotations

from python_qt_binding.QtWidgets import QLabel

from .view import View

__all__ = ["LogsView"]


class LogsView(View):
    COMPONENTS = ("ros", "skills")

    def __init__(self, parent=None, handle=None):
        super().__init__(parent, handle)
        self.body.addWidget(QLabel("Logs", self), 1)
        self.listen()
