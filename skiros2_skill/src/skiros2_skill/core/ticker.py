"""The ticker of a skill manager: the thread that ticks every task at a fixed rate, and its supervisor.

One *ticker thread* ticks the tasks one after the other, every period (tasks that are new or preempted at once,
between periods). A task's tick runs skill code, which may block (a ``time.sleep``, a service call that does not
answer, an endless loop): the *supervisor* thread watches the tick in progress, and when one task's tick has run
longer than the tick deadline it leaves that thread to the blocked task (*detaches* it) and starts a new ticker
thread, which ticks the other tasks at their rate and skips the blocked one until its tick returns. The supervisor
looks every half deadline while there are tasks, so a blocked tick holds the others at most 1.5 deadlines. The detached
thread finishes that one tick (its bookkeeping included) and ends. The supervisor also restarts the ticker thread
if it ever dies, with an error log that says so.

The ticker is plain Python; what it ticks is its *owner* (the skill manager's TaskTable, ``task_table.py``):

- ``owner.has_tasks()``: True while there is a task;
- ``owner.tick_loop(thread)``: tick every task once (``thread`` is the :class:`TickerThread` it runs on);
- ``owner.tick_urgent(thread)``: tick the tasks that must not wait for the period (new, preempted);
- ``owner.on_detached(entry, took, thread)``: the supervisor left ``thread`` to the blocked task ``entry``.

Before each task's tick the owner calls ``thread.begin(entry)``, after it ``thread.end()``, and stops its loop
when ``thread.detached`` became true meanwhile.
"""

from __future__ import annotations

import math
import threading
import time
import traceback

import skiros2_common.tools.logger as log

__all__ = ["CATCH_UP", "DEFAULT_TICK_DEADLINE", "DEFAULT_TICK_RATE", "Ticker", "TickerThread", "positive_number"]

_TAG = "SkillManager"
DEFAULT_TICK_RATE = 25.0
DEFAULT_TICK_DEADLINE = 0.1  # s a task's tick may hold the ticker before it is left to its own thread
CATCH_UP = 2  # periods a late ticker may tick back to back to keep the average rate
IDLE_CHECK = 1.0  # s between the supervisor's checks while there is no task


def positive_number(value, what, unit):
    """``value`` as a float if it is a finite number > 0, else ValueError naming ``what``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{what} must be a number of {unit} > 0, got {value!r}")
    return number


class TickerThread:
    """One thread that ticks tasks: the ticker's current one, or one left with a blocked task (``detached``).

    ``entry`` is what it ticks now (the owner's task entry) and ``since`` when that tick began (monotonic).
    """

    __slots__ = ("detached", "entry", "lock", "name", "since", "thread")

    def __init__(self, name):
        self.name = name
        self.lock = threading.Lock()
        self.entry = None
        self.since = 0.0
        self.detached = False
        self.thread = None

    def begin(self, entry):
        with self.lock:
            self.entry = entry
            self.since = time.monotonic()

    def end(self):
        """The tick is over; returns True if this thread was detached meanwhile (it must stop ticking)."""
        with self.lock:
            self.entry = None
            return self.detached

    def alive(self):
        return self.thread is not None and self.thread.is_alive()


class Ticker:
    """Ticks the owner's tasks at ``rate`` Hz on a supervised thread (see the module documentation).

    Args:
        owner: what it ticks (a TaskTable; see the module documentation).
        rate: ticks per second.
        deadline: seconds one task's tick may take before the ticking goes on without it on a new thread.

    Attributes:
        loops: tick loops done; ``restarts``: ticker threads restarted after they died; ``detached``: ticker
            threads left to a blocked task.
    """

    def __init__(self, owner, rate=DEFAULT_TICK_RATE, deadline=DEFAULT_TICK_DEADLINE):
        self._owner = owner
        self.rate = rate
        self.deadline = deadline
        self._cond = threading.Condition()
        self._woken = False
        self._stop = False
        self.loops = 0
        self.restarts = 0
        self.detached = 0
        self._count = 0
        self._current = None
        self._supervisor = None
        self._supervisor_wake = threading.Event()

    # --- settings -------------------------------------------------------------------------------
    @property
    def rate(self):
        """Ticks per second."""
        return self._rate

    @rate.setter
    def rate(self, rate):
        self._rate = positive_number(rate, "the tick rate", "Hz")

    @property
    def deadline(self):
        """Seconds one task's tick may hold the others."""
        return self._deadline

    @deadline.setter
    def deadline(self, deadline):
        self._deadline = positive_number(deadline, "the tick deadline", "s")

    # --- life cycle -----------------------------------------------------------------------------
    def start(self):
        self._start_supervisor()
        with self._cond:
            self._replace()

    def alive(self):
        """True while the current ticker thread runs."""
        current = self._current
        return current is not None and current.alive()

    @property
    def current(self):
        """The TickerThread that ticks now."""
        return self._current

    def wake(self):
        """Tick the urgent tasks now (and wake up from idle)."""
        with self._cond:
            self._woken = True
            self._cond.notify_all()
        self._supervisor_wake.set()

    def stop(self, timeout=5.0):
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        self._supervisor_wake.set()
        current = self._current
        if current is not None and current.alive() and threading.current_thread() is not current.thread:
            current.thread.join(timeout)

    def _replace(self):
        """A new current ticker thread (holding ``_cond``)."""
        self._count += 1
        t = TickerThread(f"skill-ticker-{self._count}")
        t.thread = threading.Thread(target=self._run, args=(t,), name=t.name, daemon=True)
        self._current = t
        self._woken = True
        t.thread.start()
        return t

    def _start_supervisor(self):
        supervisor = threading.Thread(target=self._supervise, name="skill-ticker-supervisor", daemon=True)
        supervisor.start()
        self._supervisor = supervisor  # only a started thread: the ticker restarts a supervisor that is not alive

    # --- the ticker thread ----------------------------------------------------------------------
    def _run(self, t):
        try:
            self._loop(t)
        except BaseException as exc:  # noqa: BLE001 - the supervisor restarts the ticker; say why it died
            if not self._stop and t is self._current:
                log.error(_TAG, f"The ticker thread {t.name} died: {type(exc).__name__}: {exc}\n"
                                f"{traceback.format_exc()}The supervisor restarts it. This is a bug of the skill "
                                "manager: please report it with this log.")
                self._supervisor_wake.set()
            elif not self._stop:
                log.warn(_TAG, f"The ticker thread {t.name}, left to a blocked task, ended with "
                               f"{type(exc).__name__}: {exc}")

    def _loop(self, t):
        owner = self._owner
        next_tick = None
        while True:
            with self._cond:
                while not self._stop and t is self._current and not owner.has_tasks():
                    self._woken = False
                    next_tick = None
                    self._cond.wait()
                if self._stop or t is not self._current:
                    return
                if next_tick is not None:
                    # wait for the period, ticking urgent tasks (new, preempted) as they come
                    while not self._stop and t is self._current:
                        remaining = next_tick - time.monotonic()
                        if remaining <= 0:
                            break
                        if self._woken:
                            self._woken = False
                            self._cond.release()
                            try:
                                owner.tick_urgent(t)
                            finally:
                                self._cond.acquire()
                            continue
                        self._cond.wait(remaining)
                    if self._stop or t is not self._current:
                        return
                self._woken = False
            supervisor = self._supervisor
            if supervisor is not None and not supervisor.is_alive() and not self._stop:
                log.error(_TAG, "The ticker's supervisor thread died: restarting it")
                self._start_supervisor()
            started = time.monotonic()
            owner.tick_loop(t)
            if t.detached:
                return
            self.loops += 1
            period = 1.0 / self._rate
            next_tick = (next_tick if next_tick is not None else started) + period
            now = time.monotonic()
            if next_tick < now - CATCH_UP * period:  # far behind (an overloaded machine): restart the schedule
                next_tick = now

    # --- the supervisor -------------------------------------------------------------------------
    def _supervise(self):
        while not self._stop:
            try:
                if self._owner.has_tasks():
                    time.sleep(self._deadline / 2)  # cheaper than a timed wait; a tick overruns by 50 % at most
                else:
                    self._supervisor_wake.wait(IDLE_CHECK)  # wake() ends it when a task comes
                    self._supervisor_wake.clear()
                if self._stop:
                    return
                self._check()
            except BaseException as exc:  # noqa: BLE001 - the supervisor must outlive anything
                log.error(_TAG, f"The ticker's supervisor: {type(exc).__name__}: {exc}\n{traceback.format_exc()}")
                time.sleep(0.1)

    def _check(self):
        with self._cond:
            if self._stop:
                return
            t = self._current
            if not t.alive():
                self.restarts += 1
                log.error(_TAG, f"The ticker thread {t.name} is dead: starting a new one (restart {self.restarts})")
                self._replace()
                return
        with t.lock:
            entry = t.entry
            if entry is None or t.detached:
                return
            took = time.monotonic() - t.since
            if took <= self._deadline:
                return
            t.detached = True
        with self._cond:
            if self._current is t and not self._stop:
                self.detached += 1
                self._replace()
                self._cond.notify_all()
        self._owner.on_detached(entry, took, t)
