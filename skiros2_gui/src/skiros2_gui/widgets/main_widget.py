"""The combined SkiROS2 GUI (the original's ``Skiros`` plugin): Task, World model and Logs tabs."""

from __future__ import annotations

from python_qt_binding.QtWidgets import QTabWidget, QVBoxLayout, QWidget

from skiros2_gui.core.settings import read_int
from skiros2_gui.resources import icon

from .bridge import BackendHandle
from .logs_view import LogsView
from .skills_view import SkillsView
from .world_model_view import WorldModelView

__all__ = ["SkirosWidget"]


class SkirosWidget(QWidget):
    """Three tabs over one Backend connection."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("SkirosWidget")
        self.setWindowIcon(icon("skiros"))
        self._handle = BackendHandle()
        self.backend = self._handle.backend
        self.tabs = QTabWidget(self)
        self.skills = SkillsView(self, self._handle)
        self.world_model = WorldModelView(self, self._handle)
        self.logs = LogsView(self, self._handle)
        self.tabs.addTab(self.skills, icon("skill"), "Task")
        self.tabs.addTab(self.world_model, icon("scene"), "World Model")
        self.tabs.addTab(self.logs, icon("category"), "Logs")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.tabs)

    def views(self):
        return (self.skills, self.world_model, self.logs)

    def save_settings(self, settings):
        settings.set_value("current_tab", self.tabs.currentIndex())
        for name, view in zip(("task", "world_model", "logs"), self.views(), strict=True):
            view.save_settings(settings.get_settings(name))

    def restore_settings(self, settings):
        for name, view in zip(("task", "world_model", "logs"), self.views(), strict=True):
            view.restore_settings(settings.get_settings(name))
        self.tabs.setCurrentIndex(read_int(settings, "current_tab", 0))

    def shutdown(self):
        for view in self.views():
            view.shutdown()
        self._handle.close()
