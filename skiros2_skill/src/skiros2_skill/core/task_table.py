"""The task table of a skill manager: its tasks by id, the commands on them, and the ticking (reference §5.3).

Tasks are added paused or started; ``-1`` (or None) as a task id means every task. A started or preempted task
is marked *urgent*: the ticker ticks it at once, between its periods. The table is the owner the
:class:`~skiros2_skill.core.ticker.Ticker` ticks (``has_tasks``, ``tick_loop``, ``tick_urgent``,
``on_detached``): each tick of a task publishes its progress to the observers, a finished task leaves the table
(its end is remembered for the last 100 tasks) and gives its node ids back. A task whose tick blocks is reported
once a second (:data:`HEARTBEAT`) and, when preempted, interrupted and at last abandoned (see
:meth:`TaskTable.preempt`).
"""

from __future__ import annotations

import collections
import threading
import time

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import SkillCore, State

from .task_builder import CommandError
from .ticker import DEFAULT_TICK_DEADLINE, DEFAULT_TICK_RATE, Ticker

__all__ = ["HEARTBEAT", "PREEMPT_WAIT", "RELEASE_DELAY", "TaskTable"]

_TAG = "SkillManager"
PREEMPT_WAIT = 5.0
HEARTBEAT = 1.0  # s: the progress of a paused or blocked task is published this often
RELEASE_DELAY = 1000  # finished tasks before a task id is handed out again
RECENT = 100  # ended tasks remembered (wait_task)


class _TaskEntry:
    """A task in the table and what the ticking knows about it."""

    __slots__ = ("task", "urgent", "done", "author", "error", "published", "busy", "abandoned")

    def __init__(self, task, author):
        self.task = task
        self.author = author
        self.urgent = True
        self.done = threading.Event()
        self.error = None
        self.published = 0.0
        self.busy = False  # a thread ticks it now
        self.abandoned = False  # preempted while blocked, and given up on (its tick never returned)


class TaskTable:
    """The tasks of one skill manager and the ticker that ticks them. Thread-safe.

    Args:
        tick_rate: ticks per second.
        tick_deadline: seconds one task's tick may take before the others are ticked without it.
    """

    def __init__(self, tick_rate=DEFAULT_TICK_RATE, tick_deadline=DEFAULT_TICK_DEADLINE):
        self._tasks = {}  # id -> _TaskEntry, in start order
        self._ended_ids = collections.deque()
        self._recent = {}  # id -> _TaskEntry of the last RECENT tasks that ended
        self._lock = threading.RLock()
        self._progress_observers = []
        self._tick_observers = []
        self._ticker = Ticker(self, tick_rate, tick_deadline)

    @property
    def ticker(self):
        """The Ticker (its ``loops``, ``restarts`` and ``detached`` counters)."""
        return self._ticker

    @property
    def tasks(self):
        """Task id -> Task of the tasks that run (or are paused)."""
        with self._lock:
            return {tid: e.task for tid, e in self._tasks.items()}

    def has_tasks(self):
        with self._lock:
            return bool(self._tasks)

    def add(self, task, author="", start=False):
        """Adds a Task, paused unless ``start`` (then it is ticked at once). Returns its id."""
        task.blocked_after = self._ticker.deadline
        if not start:
            task.pause()
        entry = _TaskEntry(task, author)
        with self._lock:
            self._recent.pop(task.id, None)
            self._tasks[task.id] = entry
        if start:
            self._ticker.wake()
        return task.id

    def _entry(self, task_id):
        with self._lock:
            entry = self._tasks.get(task_id)
        if entry is None:
            raise CommandError(f"no task {task_id} (tasks: {', '.join(map(str, self._tasks)) or 'none'})")
        return entry

    def _select(self, task_id):
        if task_id is None or task_id == -1:
            with self._lock:
                return list(self._tasks.values())
        return [self._entry(task_id)]

    def resume(self, task_id):
        """Starts (or resumes) a task; returns its id.

        Raises:
            CommandError: no such task.
        """
        entry = self._entry(task_id)
        entry.task.resume()
        entry.urgent = True
        self._ticker.wake()
        return task_id

    def pause(self, task_id=-1):
        """Stops ticking a task (-1: all), keeping its state. Returns the ids acted on."""
        entries = self._select(task_id)
        for e in entries:
            e.task.pause()
        return [e.task.id for e in entries]

    def tick_once(self, task_id=-1):
        """Ticks a task (-1: all) exactly once more and pauses it. Returns the ids acted on."""
        entries = self._select(task_id)
        for e in entries:
            e.task.tick_once()
            e.urgent = True
        self._ticker.wake()
        return [e.task.id for e in entries]

    def preempt(self, task_id=-1, wait=PREEMPT_WAIT):
        """Preempts a task (-1: all): every running skill gets onPreempt and onEnd; the task ends with Failure.

        Blocks until the preempted tasks ended (at most ``wait`` seconds). A task whose tick is blocked in a skill
        is interrupted (``Task.interrupt``: the skill gets TaskInterrupted at its next Python instruction, then
        onPreempt and onEnd); one whose tick still has not returned after ``wait`` is abandoned: it is reported
        ended (Failure) and forgotten, and its thread is left to the skill. Returns the ids acted on.
        """
        entries = self._select(task_id)
        for e in entries:
            e.task.preempt()
            e.urgent = True
        self._ticker.wake()
        deadline = time.monotonic() + wait
        pending = list(entries)
        while pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            for e in pending:
                if e.task.busy_for() > self._ticker.deadline:
                    e.task.interrupt()
            pending[0].done.wait(min(0.05, remaining))
            pending = [e for e in pending if not e.done.is_set()]
        for e in pending:
            if not self._abandon(e, wait):
                log.warn(_TAG, f"task {e.task.id} did not end within {wait} s of its preemption")
        return [e.task.id for e in entries]

    def _abandon(self, entry, waited):
        """Gives up on a preempted task whose tick does not return. False if its tick returned meanwhile."""
        task = entry.task
        with self._lock:
            if not entry.busy or entry.abandoned:
                return False
            activity = task.activity() or "its tick"
            message = (f"Preempted, but {activity} did not return within {waited:g} s ({task.busy_for():.1f} s "
                       "blocked): the task is abandoned. Its thread is left to the skill (Python cannot stop a "
                       "thread); if the skill returns, onPreempt and onEnd run then")
            entry.abandoned = True
            task.abandon(message)
            self._tasks.pop(task.id, None)
            self._recent[task.id] = entry
        log.error(_TAG, f"task {task.id}: {message}")
        self._notify_progress(task)
        entry.done.set()
        return True

    def wait(self, task_id, timeout=None):
        """Waits until a task ends (or ended recently); returns its final state (None on timeout).

        Raises:
            CommandError: no such task.
        """
        with self._lock:
            entry = self._tasks.get(task_id) or self._recent.get(task_id)
        if entry is None:
            raise CommandError(f"no task {task_id}")
        if not entry.done.wait(timeout):
            return None
        return State.Failure if entry.abandoned or entry.error else entry.task.state

    def print_tree(self, task_id):
        """The task's tree as text."""
        return self._entry(task_id).task.print_tree()

    def clear(self):
        """Preempts and forgets every task."""
        self.preempt(-1)
        with self._lock:
            self._tasks.clear()

    # --- observers ------------------------------------------------------------------------------
    def observe_progress(self, callback):
        """``callback(task)`` after each tick of a task (the final one included), and once a second for a paused
        task, on the ticker thread."""
        self._progress_observers.append(callback)

    def observe_tick(self, callback):
        """``callback()`` after each tick loop over all tasks, on the ticker thread."""
        self._tick_observers.append(callback)

    # --- ticking (the Ticker's owner; the ticker thread) ------------------------------------------------------------
    def _notify_progress(self, task):
        for cb in self._progress_observers:
            try:
                cb(task)
            except BaseException as exc:  # noqa: BLE001 - an observer must not stop the ticking
                log.error(_TAG, f"progress observer raised {type(exc).__name__}: {exc}")

    def _tick_entry(self, entry, thread):
        """One tick of one task on ``thread`` (a TickerThread); its progress; its end."""
        task = entry.task
        entry.urgent = False
        before = task.ticks
        entry.busy = True
        thread.begin(entry)
        try:
            try:
                state = task.tick()
            except BaseException as exc:  # noqa: BLE001 - the engine isolates skills; the last line of defence
                log.error(_TAG, f"task {task.id}: the tick raised {type(exc).__name__}: {exc}")
                entry.error = f"{type(exc).__name__}: {exc}"
                task.end_with_error(f"the tick raised {entry.error}")
                state = State.Failure
        finally:
            with self._lock:
                entry.busy = False
                abandoned = entry.abandoned
            detached = thread.end()
        if abandoned:
            task.preempt_now()
            self._release(task)
            log.warn(_TAG, f"task {task.id}: the abandoned tick returned; its tree is preempted")
            return
        finished = state in (State.Success, State.Failure) or entry.error is not None
        now = time.monotonic()
        if task.ticks != before or finished or detached or now - entry.published >= HEARTBEAT:
            entry.published = now
            self._notify_progress(task)
        if finished:
            with self._lock:
                self._tasks.pop(task.id, None)
                self._recent[task.id] = entry
                while len(self._recent) > RECENT:
                    self._recent.pop(next(iter(self._recent)))
            self._release(task)
            entry.done.set()
            log.info(_TAG, f"task {task.id} ended: {state.name} {task.message[:300]}".rstrip())

    def _heartbeat_blocked(self, entry):
        """The progress of a task blocked on another thread, once a second (it says that it is blocked)."""
        now = time.monotonic()
        if now - entry.published >= HEARTBEAT:
            entry.published = now
            self._notify_progress(entry.task)

    def tick_loop(self, thread):
        """Ticks every task once on ``thread`` (the ticker's TickerThread), then calls the tick observers."""
        with self._lock:
            entries = list(self._tasks.values())
        for entry in entries:
            if entry.busy:
                self._heartbeat_blocked(entry)
                continue
            self._tick_entry(entry, thread)
            if thread.detached:
                return  # this thread stays with the blocked task; a new one ticks the others
        for cb in self._tick_observers:
            try:
                cb()
            except BaseException as exc:  # noqa: BLE001 - an observer must not stop the ticking
                log.error(_TAG, f"tick observer raised {type(exc).__name__}: {exc}")

    def tick_urgent(self, thread):
        """Ticks the tasks that must not wait for the period (new, resumed, preempted) on ``thread``."""
        with self._lock:
            entries = [e for e in self._tasks.values() if e.urgent and not e.busy]
        for entry in entries:
            self._tick_entry(entry, thread)
            if thread.detached:
                return

    def on_detached(self, entry, took, thread):
        """The ticker left ``thread`` to a task whose tick overran the deadline (the supervisor's thread)."""
        task = entry.task
        log.warn(_TAG, f"task {task.id} is blocked: its tick has run {took:.2f} s (tick deadline "
                       f"{self._ticker.deadline:g} s) in {task.activity() or 'the tree'}; the other tasks go on "
                       f"without it (its thread {thread.name} waits for it)")
        entry.published = 0.0  # its next heartbeat reports it blocked at once

    def _release(self, task):
        """Gives the node ids of a finished task back (the progress messages carry ids as int16). The task id
        (the root's) is given back only after RELEASE_DELAY more tasks ended, so that clients do not confuse a
        new task with a recent one."""
        for node in task.nodes():
            if node is not task.root:
                SkillCore.gen_id.removeId(node.id)
        self._ended_ids.append(task.id)
        while len(self._ended_ids) > RELEASE_DELAY:
            SkillCore.gen_id.removeId(self._ended_ids.popleft())
