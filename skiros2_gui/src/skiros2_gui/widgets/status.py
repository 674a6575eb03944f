"""What the GUI waits for and what went wrong: a banner over a view and a message line under it."""

from __future__ import annotations

import time

from python_qt_binding.QtCore import Qt, QTimer
from python_qt_binding.QtWidgets import QFrame, QHBoxLayout, QLabel, QSizePolicy, QVBoxLayout

__all__ = ["MessageLine", "StatusBanner"]

_STYLES = {
    "waiting": "background:#fff4d6; color:#5c4000; border:1px solid #e6c36a; border-radius:3px; padding:3px 6px;",
    "error": "background:#fde2df; color:#6b1410; border:1px solid #e59a93; border-radius:3px; padding:3px 6px;",
}
_ICONS = {"waiting": "\u23f3", "error": "\u26a0"}


class StatusBanner(QFrame):
    """Shows, for the components a view depends on, every one that is not connected (hidden when all are).

    Args:
        components: e.g. ``("ros", "wm")`` (names of the Backend's ``status`` events).
    """

    def __init__(self, components, parent=None):
        super().__init__(parent)
        self.setObjectName("statusBanner")
        self._components = tuple(components)
        self._states = {}
        self._labels = {}
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 4)
        layout.setSpacing(2)
        for c in self._components:
            label = QLabel(self)
            label.setWordWrap(True)
            label.setTextInteractionFlags(Qt.TextSelectableByMouse)
            label.hide()
            layout.addWidget(label)
            self._labels[c] = label
        self.setVisible(False)

    def set_status(self, component, level, text):
        if component not in self._labels:
            return
        self._states[component] = (level, text)
        label = self._labels[component]
        if level == "ok":
            label.hide()
        else:
            label.setStyleSheet(_STYLES.get(level, _STYLES["waiting"]))
            label.setText(f"{_ICONS.get(level, '')} {text}")
            label.show()
        self.setVisible(any(lv != "ok" for lv, _ in self._states.values()))

    def text(self):
        """The texts shown now (tests and the status tip read it)."""
        return "\n".join(t for c, (lv, t) in self._states.items() if lv != "ok")

    def level(self, component):
        return self._states.get(component, ("", ""))[0]


class MessageLine(QFrame):
    """The last message for the user (a command sent, a call that failed); it fades after a while."""

    def __init__(self, parent=None, keep_s=12.0):
        super().__init__(parent)
        self._keep = keep_s
        self._label = QLabel(self)
        self._label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self._label.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Preferred)
        self._label.setWordWrap(True)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self._label)
        self._shown_at = 0.0
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(self._fade)
        self.history = []       # (time, level, text), the last 200

    def show_message(self, level, text):
        colour = {"error": "#a0201a", "ok": "#2d6b1f"}.get(level, "#404040")
        self._label.setStyleSheet(f"color:{colour};")
        self._label.setText(text)
        self.history.append((time.time(), level, text))
        del self.history[:-200]
        self._timer.start(int(self._keep * 1000))

    def text(self):
        return self._label.text()

    def _fade(self):
        self._label.setText("")
