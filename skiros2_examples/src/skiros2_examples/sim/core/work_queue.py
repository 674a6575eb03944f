"""Work for the simulation's thread: other threads submit calls and wait for their results.

pybullet is not thread-safe, so ROS callbacks never touch the simulation: they submit a function, which the
simulation's thread calls between two steps with the simulation as argument, and wait on the returned
``concurrent.futures.Future`` (its ``result(timeout)`` re-raises what the function raised).
"""

import queue
from concurrent.futures import Future

__all__ = ["WorkQueue"]


class WorkQueue:
    """Calls submitted from any thread, run by one thread."""

    def __init__(self):
        self._calls = queue.SimpleQueue()

    def submit(self, fn):
        """Queues ``fn(sim)``; returns a Future of its result."""
        future = Future()
        self._calls.put((fn, future))
        return future

    def run_pending(self, sim):
        """Runs every queued call (the simulation's thread); returns how many ran."""
        done = 0
        while True:
            try:
                fn, future = self._calls.get_nowait()
            except queue.Empty:
                return done
            if future.set_running_or_notify_cancel():
                try:
                    future.set_result(fn(sim))
                except Exception as exc:  # handed to the caller, who reports it
                    future.set_exception(exc)
            done += 1

    def fail_pending(self, reason):
        """Fails every queued call with ``RuntimeError(reason)`` (when the simulation stops)."""
        while True:
            try:
                _, future = self._calls.get_nowait()
            except queue.Empty:
                return
            if future.set_running_or_notify_cancel():
                future.set_exception(RuntimeError(reason))
