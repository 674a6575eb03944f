"""The base of the GUI's views: the shared Backend, a status banner, a message line, settings hooks."""

from __future__ import annotations

from python_qt_binding.QtWidgets import QHBoxLayout, QLineEdit, QPushButton, QToolButton, QVBoxLayout, QWidget

from .bridge import BackendHandle
from .status import MessageLine, StatusBanner

__all__ = ["View", "add_remove_buttons", "filter_box", "media_buttons"]


def filter_box(parent, placeholder, on_change):
    """A line edit for filter words, with a clear button; ``on_change(text)`` as it changes."""
    box = QLineEdit(parent)
    box.setPlaceholderText(placeholder)
    box.setClearButtonEnabled(True)
    box.textChanged.connect(on_change)
    return box


def add_remove_buttons(parent, layout, add, remove, stretch=True):
    """``+`` and ``−`` tool buttons appended to ``layout``: ``add``/``remove`` are ``(tooltip, slot)``."""
    if stretch:
        layout.addStretch(1)
    buttons = []
    for text, (tip, slot) in (("+", add), ("\u2212", remove)):
        b = QToolButton(parent)
        b.setText(text)
        b.setToolTip(tip)
        b.setMinimumWidth(28)
        b.clicked.connect(slot)
        layout.addWidget(b)
        buttons.append(b)
    return buttons


def media_buttons(parent, specs):
    """Push buttons with the style's media icons: ``specs`` = [(QStyle icon, text, tooltip, slot)]; a row layout
    holding them is the last item returned."""
    row = QHBoxLayout()
    out = []
    for icon, text, tip, slot in specs:
        b = QPushButton(parent.style().standardIcon(icon), text, parent)
        b.setToolTip(tip)
        b.clicked.connect(slot)
        row.addWidget(b)
        out.append(b)
    return out + [row]



class View(QWidget):
    """A view of the GUI (a tab of the combined plugin, or a plugin of its own).

    Subclasses put their content into ``self.body`` (a QVBoxLayout), list the backend components they depend
    on in ``COMPONENTS``, react to backend events in ``on_<event>`` methods (``on_status`` is handled here;
    ``on_progress``, ``on_scene``, ``on_agents``, ... as they need) and call :meth:`listen` at the end of their
    constructor (the backend then hands them its current state).

    Args:
        handle: a BackendHandle to share (the combined plugin gives its tabs one); default: a new one.
    """

    COMPONENTS = ("ros",)

    def __init__(self, parent=None, handle=None):
        super().__init__(parent)
        self._shut = False
        self._listening = False
        self._own_handle = handle is None
        self.banner = StatusBanner(self.COMPONENTS, self)
        self.messages = MessageLine(self)
        outer = QVBoxLayout(self)
        outer.setContentsMargins(6, 6, 6, 2)
        outer.setSpacing(4)
        outer.addWidget(self.banner)
        self.body = QVBoxLayout()
        self.body.setContentsMargins(0, 0, 0, 0)
        outer.addLayout(self.body, 1)
        outer.addWidget(self.messages)
        self._handle = handle if handle is not None else BackendHandle()
        self.backend = self._handle.backend

    def listen(self):
        """Starts taking backend events (call once the view's widgets exist)."""
        if not self._listening:
            self._listening = True
            self.backend.add_listener(self)

    # --- backend events (GUI thread) ------------------------------------------------------------
    def on_backend(self, event, data):
        if self._shut:
            return
        handler = getattr(self, f"on_{event}", None)
        if handler is not None:
            handler(data)

    def on_status(self, data):
        component, level, text = data
        self.banner.set_status(component, level, text)

    def on_notice(self, data):
        level, text = data
        self.notify(level, text)

    def notify(self, level, text):
        self.messages.show_message(level, text)

    def call_failed(self, what):
        """An ``on_error`` for backend calls: says what failed in the message line."""
        return lambda exc: self.notify("error", f"{what}: {exc}")

    # --- settings and end -----------------------------------------------------------------------
    def save_settings(self, settings):
        """Writes the view's state into a Settings group (rqt's or the host's)."""

    def restore_settings(self, settings):
        """Reads the view's state from a Settings group."""

    def shutdown(self):
        if self._shut:
            return
        self._shut = True
        self.backend.remove_listener(self)
        if self._own_handle:
            self._handle.close()
