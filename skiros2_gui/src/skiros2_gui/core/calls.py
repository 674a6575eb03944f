"""Blocking calls (ROS services) run off the GUI thread, each with a deadline.

The GUI thread never waits on a service: it :meth:`CallRunner.submit`\\s a function and gets its result
(or its error) later, through the ``post`` function the GUI gives (which runs a callable on the GUI
thread). A call that has not answered by its deadline is reported as timed out at once and its late
answer, if it ever comes, is dropped; the user can act again meanwhile.

Calls run on *lanes* (``"wm"``, one per skill manager ...), each with its own worker threads, so a world
model that does not answer does not hold up the commands to a robot. A call with a ``key`` replaces a
call of the same key that waits on its lane (a refresh asked for twice runs once).
"""

from __future__ import annotations

import collections
import threading
import time

__all__ = ["CallHandle", "CallRunner", "CallTimeout"]


class CallTimeout(Exception):
    """The call did not answer within its timeout (the message says what and how long)."""


class CallHandle:
    """One submitted call: ``done`` once it answered, failed or timed out; ``cancel()`` drops its outcome."""

    __slots__ = ("what", "fn", "on_done", "on_error", "deadline", "timeout", "key", "lane", "state", "started")

    def __init__(self, what, fn, on_done, on_error, timeout, key, lane):
        self.what = what
        self.fn = fn
        self.on_done = on_done
        self.on_error = on_error
        self.timeout = timeout
        self.deadline = time.monotonic() + timeout
        self.key = key
        self.lane = lane
        self.state = "queued"     # queued, running, done, failed, timed_out, cancelled
        self.started = None

    @property
    def done(self):
        return self.state in ("done", "failed", "timed_out", "cancelled")

    def cancel(self):
        if not self.done:
            self.state = "cancelled"


class _Lane:
    def __init__(self, name, workers):
        self.name = name
        self.queue = collections.deque()
        self.cond = threading.Condition()
        self.workers = workers
        self.threads = []
        self.busy = 0


class CallRunner:
    """Runs calls on worker threads (see the module docstring).

    Args:
        post: ``post(fn)`` runs ``fn()`` on the GUI thread (thread-safe).
        workers: threads per lane.
    """

    def __init__(self, post, workers=2):
        self._post = post
        self._workers = workers
        self._lanes = {}
        self._lock = threading.Lock()
        self._pending = set()
        self._stopped = False
        self.late_answers = 0

    def submit(self, fn, on_done=None, on_error=None, timeout=5.0, key=None, lane="default", what="call"):
        """Runs ``fn()`` on ``lane``; ``on_done(result)`` or ``on_error(exception)`` run on the GUI thread.

        Returns:
            CallHandle
        """
        handle = CallHandle(what, fn, on_done, on_error, timeout, key, lane)
        if self._stopped:
            handle.state = "cancelled"
            return handle
        lane_obj = self._lane(lane)
        with lane_obj.cond:
            if key is not None:
                for queued in list(lane_obj.queue):
                    if queued.key == key and queued.state == "queued":
                        queued.state = "cancelled"
                        lane_obj.queue.remove(queued)
            lane_obj.queue.append(handle)
            lane_obj.cond.notify()
        with self._lock:
            self._pending.add(handle)
        return handle

    def pending(self, lane=None):
        with self._lock:
            return [h for h in self._pending if not h.done and (lane is None or h.lane == lane)]

    def check_deadlines(self, now=None):
        """Reports the calls past their deadline as timed out (called on the GUI thread, e.g. by a timer)."""
        now = time.monotonic() if now is None else now
        with self._lock:
            expired = [h for h in self._pending if not h.done and now > h.deadline]
            for h in expired:
                h.state = "timed_out"
                self._pending.discard(h)
            self._pending = {h for h in self._pending if not h.done}
        for h in expired:
            if h.on_error is not None:
                h.on_error(CallTimeout(f"no answer within {h.timeout:g} s ({h.what}): the server is slow or stopped; "
                                       "what was asked may still be done when it answers"))
        return expired

    def _lane(self, name):
        with self._lock:
            lane = self._lanes.get(name)
            if lane is None:
                lane = self._lanes[name] = _Lane(name, self._workers)
            while len(lane.threads) < lane.workers:
                t = threading.Thread(target=self._work, args=(lane,), name=f"skiros_gui-{name}", daemon=True)
                lane.threads.append(t)
                t.start()
            return lane

    def _work(self, lane):
        while True:
            with lane.cond:
                while not lane.queue and not self._stopped:
                    lane.cond.wait()
                if self._stopped:
                    return
                handle = lane.queue.popleft()
                if handle.state != "queued":
                    continue
                handle.state = "running"
                handle.started = time.monotonic()
            try:
                result, error = handle.fn(), None
            except Exception as exc:  # noqa: BLE001 - handed to on_error on the GUI thread
                result, error = None, exc
            self._post(lambda h=handle, r=result, e=error: self._finish(h, r, e))

    def _finish(self, handle, result, error):
        if handle.state != "running":        # timed out or cancelled meanwhile: the answer is late
            self.late_answers += 1
            return
        handle.state = "done" if error is None else "failed"
        with self._lock:
            self._pending.discard(handle)
        if error is None:
            if handle.on_done is not None:
                handle.on_done(result)
        elif handle.on_error is not None:
            handle.on_error(error)

    def stop(self):
        """Stops the workers (calls still running finish on their own; their answers are dropped)."""
        self._stopped = True
        with self._lock:
            lanes = list(self._lanes.values())
            for h in self._pending:
                h.cancel()
            self._pending.clear()
        for lane in lanes:
            with lane.cond:
                lane.cond.notify_all()
