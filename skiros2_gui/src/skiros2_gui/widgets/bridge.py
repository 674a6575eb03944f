"""The GUI thread's side of the Backend: callables posted from any thread, and the pump timer.

``post(fn)`` (thread-safe) runs ``fn`` on the GUI thread through a queued Qt signal. A timer calls
``Backend.pump()`` ten times a second: that is the rate at which the views take what changed (tasks, log
lines, scene), however fast it arrives.
"""

from __future__ import annotations

import traceback

from python_qt_binding.QtCore import QObject, Qt, QTimer, Signal

import skiros2_common.tools.logger as log
from skiros2_gui.ros import backend as backend_mod

__all__ = ["BackendHandle", "PUMP_PERIOD_MS", "post"]

PUMP_PERIOD_MS = 100


class _Poster(QObject):
    _call = Signal(object)

    def __init__(self):
        super().__init__()
        self._call.connect(self._run, Qt.QueuedConnection)
        self.timer = QTimer(self)
        self.timer.setInterval(PUMP_PERIOD_MS)
        self.timer.timeout.connect(self._pump)
        self.backend = None

    def post(self, fn):
        self._call.emit(fn)

    @staticmethod
    def _run(fn):
        try:
            fn()
        except Exception as exc:  # noqa: BLE001 - a failing update must not take the GUI down
            log.error("skiros_gui", f"GUI update failed: {type(exc).__name__}: {exc}\n{traceback.format_exc()}")

    def _pump(self):
        if self.backend is not None:
            self._run(self.backend.pump)


_poster = None


def _get_poster():
    global _poster
    if _poster is None:
        _poster = _Poster()
    return _poster


def post(fn):
    """Runs ``fn()`` on the GUI thread (from any thread)."""
    _get_poster().post(fn)


class BackendHandle:
    """A widget's use of the shared Backend: ``handle.backend``; ``close()`` when the widget goes away."""

    def __init__(self, author="skiros_gui"):
        poster = _get_poster()
        self.backend = backend_mod.acquire(poster.post, author)
        poster.backend = self.backend
        if not poster.timer.isActive():
            poster.timer.start()
        self._closed = False

    def close(self):
        if self._closed:
            return
        self._closed = True
        backend_mod.release(self.backend)
        poster = _get_poster()
        if backend_mod.current() is None:
            poster.timer.stop()
            poster.backend = None
