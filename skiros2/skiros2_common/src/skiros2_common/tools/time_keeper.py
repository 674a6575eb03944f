"""A stopwatch for measuring and averaging durations in loops (monotonic clock)."""

from collections import deque
from itertools import islice
from time import monotonic

from . import logger as log

__all__ = ["TimeKeeper"]


class TimeKeeper:
    """Measures time since creation/reset and between :meth:`tic` and :meth:`toc`, and averages the tocs."""

    def __init__(self, name="", history=1000):
        """Create a stopwatch started now.

        Args:
            name (str): tag used by :meth:`print_elapsed`.
            history (int): how many :meth:`toc` intervals are remembered for :meth:`get_avg_time`.
        """
        self.name = name
        self._intervals = deque(maxlen=history)
        self.reset()

    def reset(self):
        """Restart the stopwatch now and forget the recorded intervals."""
        self._start = monotonic()
        self._tic = self._start
        self._intervals.clear()

    def tic(self):
        """Start an interval now."""
        self._tic = monotonic()

    def toc(self):
        """Record and return the seconds since the last :meth:`tic` (or reset).

        Returns:
            float: the elapsed seconds.
        """
        elapsed = monotonic() - self._tic
        self._intervals.append(elapsed)
        return elapsed

    def time_from_start(self):
        """Return the seconds since creation or the last :meth:`reset`."""
        return monotonic() - self._start

    def get_avg_time(self, n=10):
        """Return the mean of the last ``n`` recorded :meth:`toc` intervals, or 0.0 when none is recorded.

        Args:
            n (int): how many of the most recent intervals to average (fewer when fewer are recorded).
        """
        last = list(islice(reversed(self._intervals), max(int(n), 0)))
        return sum(last) / len(last) if last else 0.0

    def print_elapsed(self, msg):
        """Log (INFO) ``msg`` with the seconds since the last :meth:`tic`, without recording an interval.

        Args:
            msg (str): what was measured.

        Returns:
            float: the elapsed seconds.
        """
        elapsed = monotonic() - self._tic
        log.info(self.name or "TimeKeeper", f"{msg}: {elapsed:.6f} s")
        return elapsed
