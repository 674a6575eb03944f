"""Tasks: one skill tree with its own blackboard and preemption, ticked by the skill manager (``skill_manager.py``).

.. code-block:: python

    from skiros2_skill.core.instanciator import SkillInstanciator
    from skiros2_skill.core.skill import Root, SkillWrapper
    from skiros2_skill.core.task import Task

    instanciator = SkillInstanciator(wmi)
    instanciator.load_library("my_skill_library")
    instanciator.add_instance("my_skill")
    root = Root("root", wmi)
    root.addChild(SkillWrapper("skiros:MySkill", "my_skill", instanciator))
    task = Task(root, wmi, instanciator)
    while task.tick() is State.Running:   # 25 Hz in the skill manager
        publish(task.snapshot())
    print(task.state, task.message)

``tick`` is called from the ticking thread; ``preempt``, ``pause``, ``resume``, ``tick_once``, ``interrupt``
and ``abandon`` may be called from any thread (the first four take effect at the next ``tick``). ``snapshot``
and ``print_tree`` never wait for a tick that runs on another thread: they read the tree as it is and report the
task as blocked (see :meth:`Task.snapshot`).

A tick never raises because of a skill: every exception of skill code (``BaseException`` included) fails its
node (see ``engine.py``), and an error of the tree itself (a processor) ends the task with Failure. The one
exception is a ``KeyboardInterrupt`` on the main thread (Ctrl-C of a script that ticks the task itself): the tree
is preempted and the interrupt goes on.
"""

from __future__ import annotations

import ctypes
import threading
import time
from itertools import islice

from py_trees import display as _display
from py_trees.common import Status

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import State
from skiros2_common.core.vocabulary import Progress

from .engine import TaskContext, TaskInterrupted
from .skill import Root, SkillInterface

__all__ = ["Task", "TaskInterrupted", "raise_in_thread"]

_TAG = "task"
_FINISHED = (State.Success, State.Failure)
_STATE_VALUE = {s: s.value for s in State}
_STATE_VALUE[State.Uninitialized] = State.Idle.value  # SkillProgress knows 1..4
_SNAPSHOT_TRIES = 5  # reads of a tree that another thread is ticking (it may change while it is read)


def raise_in_thread(ident, exc_type):
    """Raises ``exc_type`` in the thread ``ident`` at its next Python instruction (CPython's
    ``PyThreadState_SetAsyncExc``); None clears a pending one. A thread blocked in C code (``time.sleep``, a
    socket read) sees it only when that call returns. Returns True if the thread was found."""
    exc = ctypes.py_object(exc_type) if exc_type is not None else None
    found = ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(ident), exc)
    if found > 1:  # cannot happen for a valid id; undo as CPython's documentation asks
        ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(ident), None)
        return False
    return found == 1


class Task:
    """One task: a Root tree, its blackboard, its preemption and pause state.

    Args:
        root: the Root of the tree (any other node is put under a new Root).
        wmi: the world model interface.
        instanciator: the SkillInstanciator that provides implementation instances.
        blackboard: initial blackboard values (ParamHandler or dict of Params), e.g. ``Robot`` set to the manager's
            robot element so that grounding never picks another robot.

    Attributes:
        id: the task id (the root node's id); the root's label becomes ``task_<id>`` if it was "root" or "".
    """

    def __init__(self, root, wmi, instanciator, blackboard=None):
        if not isinstance(root, SkillInterface):
            raise TypeError(f"Task: the root must be a skill node (Root), got {root!r}")
        if not isinstance(root, Root):
            node, root = root, Root("root", wmi)
            root.addChild(node)
        self.root = root
        self.id = root.id
        if root.label in ("", "root"):
            root.label = f"task_{self.id}"
        if root.wmi is None:
            root.wmi = wmi
        self.ctx = TaskContext(wmi, instanciator, blackboard)
        self._behaviour = self.ctx.behaviour_of(root)
        self._lock = threading.RLock()
        self._state = State.Idle
        self._preempt_requested = False
        self._paused = False
        self._ticks_allowed = 0
        self.ticks = 0
        self._tick_guard = threading.Lock()  # the ticking thread and the interrupt
        self._ticking_thread = None  # ident of the thread in tick(), and since when (monotonic)
        self._ticking_since = None
        self._interrupt_sent = False
        self._abandoned = None  # the message, once abandon() gave up on the task
        self.blocked_after = 0.1  # s: a tick running longer on another thread is reported as blocked

    # --- properties -----------------------------------------------------------------------------
    @property
    def label(self):
        return self.root.label

    @property
    def blackboard(self):
        """The task's blackboard (a ParamHandler)."""
        return self.ctx.blackboard

    @property
    def state(self):
        """Idle before the first tick, then the root's state: Running, Success or Failure."""
        return self._state

    @property
    def finished(self):
        return self._state in _FINISHED

    @property
    def paused(self):
        return self._paused

    @property
    def failures(self):
        """``[(node id, "type:label", message)]`` of the nodes that failed with a message, oldest first."""
        return list(self.ctx.failures)

    @property
    def message(self):
        """The root's progress message, followed by the last failure message when the task failed."""
        if self._abandoned is not None:
            return self._abandoned
        text = self.root.progress_msg
        if self._state is State.Failure and self.ctx.failures:
            text = f"{text}: {self.ctx.failures[-1][2]}" if text else self.ctx.failures[-1][2]
        return text

    # --- control (any thread) -------------------------------------------------------------------
    def preempt(self):
        """Requests preemption; the next ``tick`` preempts every running skill and ends the task (Failure)."""
        self._preempt_requested = True

    def pause(self):
        """Stops ticking (the state is kept) until ``resume`` or ``tick_once``."""
        self._paused = True

    def resume(self):
        """Ticks again after ``pause``."""
        self._paused = False
        self._ticks_allowed = 0

    def tick_once(self):
        """Pauses the task and lets exactly one more tick through."""
        self._paused = True
        self._ticks_allowed += 1

    def busy_for(self):
        """Seconds the tick running now has taken so far (0.0 when no tick runs)."""
        since = self._ticking_since
        return time.monotonic() - since if since is not None else 0.0

    def activity(self):
        """What the tick running now does, e.g. ``execute of skiros:Wait:wait`` (None when no tick runs)."""
        if self._ticking_since is None:
            return None
        return self.ctx.activity() or "the tree"

    def interrupt(self):
        """Preempts the task and raises :class:`TaskInterrupted` in the thread that runs its tick now (once per
        task; never in the calling thread). For a tick that blocks in a skill: the engine then preempts the
        tree (the blocked skill gets ``onPreempt`` and ``onEnd``). Returns True if it was raised.

        Python cannot stop a thread that waits in C code (``time.sleep``, a blocking socket read): it gets the
        exception only when that call returns. A skill that catches BaseException swallows it.
        """
        self._preempt_requested = True
        with self._tick_guard:
            ident = self._ticking_thread
            if self._interrupt_sent or ident is None or ident == threading.get_ident():
                return False
            self._interrupt_sent = True
            return raise_in_thread(ident, TaskInterrupted)

    def abandon(self, message):
        """Gives up on a task whose tick does not return (any thread): the task is Failure from now on with
        ``message``; when the tick returns, the tree is preempted at once and nothing else runs."""
        self._preempt_requested = True
        self._abandoned = message
        self._state = State.Failure

    @property
    def abandoned(self):
        return self._abandoned is not None

    # --- ticking (the ticker thread) ------------------------------------------------------------
    def tick(self):
        """Ticks the tree once (unless paused or finished) and returns the task's state.

        A pending preemption is applied instead: every running skill is preempted (onPreempt, then onEnd) and
        the task ends with Failure.
        """
        with self._lock:
            if self._state in _FINISHED:
                return self._state
            with self._tick_guard:
                self._ticking_thread = threading.get_ident()
                self._ticking_since = time.monotonic()
            try:
                return self._tick()
            finally:
                with self._tick_guard:
                    self._ticking_thread = None
                    self._ticking_since = None
                    if self._interrupt_sent:
                        raise_in_thread(threading.get_ident(), None)  # not delivered: the tick is over

    def _tick(self):
        if self._preempt_requested:
            return self._do_preempt()
        if self._paused:
            if self._ticks_allowed <= 0:
                return self._state
            self._ticks_allowed -= 1
        try:
            for _ in self._behaviour.tick():
                pass
        except TaskInterrupted:
            log.warn(_TAG, f"task {self.id}: interrupted ({self.ctx.activity() or 'the tree'}): preempting it")
            return self._do_preempt()
        except BaseException as exc:  # noqa: BLE001 - a failure of the tree (a processor): end the task only
            where = self.ctx.activity()
            text = f"Error in the tree{' at ' + where if where else ''}: {type(exc).__name__}: {exc}"
            log.error(_TAG, f"task {self.id}: {text}")
            self._end_with_error(text)
            if isinstance(exc, KeyboardInterrupt) and threading.current_thread() is threading.main_thread():
                raise
            return self._state
        self.ticks += 1
        if self._abandoned is not None:  # the tick that blocked returned: stop what still runs
            return self._do_preempt()
        self._state = self.root.state
        if self._state not in (State.Running, State.Success, State.Failure):
            self._state = State.Failure
        return self._state

    def _end_with_error(self, text):
        self.ctx.record_failure(self.root, text)
        self._stop_tree()
        root = self.root
        root.state = State.Failure
        root.progress_msg, root.progress_code = "End", -Progress.END
        self._state = State.Failure

    def end_with_error(self, text):
        """Ends the task with Failure because of ``text`` (its caller's tick failed): every running skill is
        preempted, the root ends ("End", -1) and ``message`` gives ``text``."""
        with self._lock:
            self._end_with_error(text)

    def preempt_now(self):
        """Applies the preemption now, on the calling thread (e.g. once an abandoned tick returned)."""
        with self._lock:
            return self._do_preempt()

    def _stop_tree(self):
        """Preempts every running skill: py_trees' stop of the tree, then any node still Running, children first
        (a tick that an exception cut short leaves py_trees statuses behind the nodes' own states)."""
        try:
            self._behaviour.stop()
        except TaskInterrupted:
            pass  # the interrupt of a preemption: the tree is being stopped anyway
        except BaseException as exc:  # noqa: BLE001 - the engine isolates skills; this is the last line
            log.error(_TAG, f"task {self.id}: stopping the tree raised {type(exc).__name__}: {exc}")
            if isinstance(exc, KeyboardInterrupt) and threading.current_thread() is threading.main_thread():
                raise
        for node in reversed(self.nodes()):  # every node after its descendants
            if node.state is State.Running:
                self.ctx.preempt(node)
                b = node.behaviour
                if b is not None:
                    b.status = Status.INVALID

    def _do_preempt(self):
        self._stop_tree()
        if self.root.state is State.Running:
            self.root.state = State.Failure
        self._state = self.root.state if self.root.state in _FINISHED else State.Failure
        if self._state is State.Idle or self._abandoned is not None:
            self._state = State.Failure
        return self._state

    def run(self, max_ticks=1000, on_tick=None):
        """Ticks until the task finishes or ``max_ticks`` ticks (tests, scripts). Returns the state."""
        for _ in range(max_ticks):
            state = self.tick()
            if on_tick is not None:
                on_tick(self)
            if state in _FINISHED:
                break
        return self._state

    # --- introspection --------------------------------------------------------------------------
    def nodes(self):
        """The nodes of the tree, root first, parents before children (depth first)."""
        out = []
        stack = [self.root]
        while stack:
            node = stack.pop()
            out.append(node)
            stack.extend(reversed(node.children))
        return out

    def _acquire_for_reading(self):
        """Takes the task's lock unless a tick on another thread holds it for longer than ``blocked_after``."""
        lock = self._lock
        if lock.acquire(False):
            return True
        wait = self.blocked_after - self.busy_for()
        return wait > 0 and lock.acquire(timeout=wait)

    def blocked_message(self):
        """``Blocked: execute of X has not returned for N s`` while a tick runs on another thread (else None)."""
        if self._ticking_since is None:
            return None
        return f"Blocked: {self.activity()} has not returned for {self.busy_for():.1f} s"

    def snapshot(self, with_params=False):
        """The progress of this task's tree: one dict per node with the SkillProgress fields.

        Keys: ``id``, ``parent_id`` (-1 for the root), ``parent_label``, ``type``, ``label``, ``processor``
        (symbol), ``state`` (State value: 1 Success, 2 Failure, 3 Running, 4 Idle), ``progress_code``,
        ``progress_period`` (s), ``progress_time`` (s since start), ``progress_message``, ``params`` (a dict
        key -> Param of the node with ``with_params``, else {}). Also ``task_id``.

        While a tick has run on another thread for longer than ``blocked_after`` seconds, the tree is read as it
        is, without waiting for that tick, and the root and the node the tick is in carry the message
        ``Blocked: execute of X has not returned for N s``. An abandoned task (:meth:`abandon`) shows its root
        ended (Failure, code -1) and that node failed with code -406, both with the abandon message.
        """
        if self._acquire_for_reading():
            try:
                return self._snapshot(with_params)
            finally:
                self._lock.release()
        out = None
        for _ in range(_SNAPSHOT_TRIES):
            try:
                out = self._snapshot(with_params)
                break
            except Exception:  # noqa: BLE001 - the tree changed while it was read: read it again
                continue
        if out is None:
            out = self._snapshot(False, root_only=True)
        self._mark_blocked(out)
        return out

    def _mark_blocked(self, out):
        node = self.ctx.active if self._ticking_since is not None else None
        if self._abandoned is not None:
            text, state, code = self._abandoned, _STATE_VALUE[State.Failure], Progress.PREEMPT_EXCEPTION
            out[0].update(state=state, progress_code=-Progress.END, progress_message=text)
        else:
            text = self.blocked_message() or "Blocked"
            state = code = None
            out[0]["progress_message"] = text
        if node is None or node is self.root:
            return
        for d in out:
            if d["id"] == node.id:
                d["progress_message"] = text
                if state is not None:
                    d.update(state=state, progress_code=code)
                break

    def _snapshot(self, with_params, root_only=False):
        # hot path: per task tick with a ~monitor subscriber. Public accessors here (progress_period, progress_time,
        # ...) cost +67%: 12,349 -> 20,662 instructions per node (callgrind, 20 tasks of 32 nodes)
        out = []
        append = out.append
        now = time.monotonic()
        task_id = self.id
        stack = [(self.root, None)]
        while stack:
            node, parent = stack.pop()
            intervals = node._tick_keeper._intervals
            n = len(intervals)
            period = sum(islice(reversed(intervals), 10)) / (n if n < 10 else 10) if n else 0.0
            append({
                "task_id": task_id,
                "id": node._id,
                "parent_id": parent._id if parent is not None else -1,
                "parent_label": parent.label if parent is not None else "",
                "type": node._type,
                "label": node.label,
                "processor": node._children_processor.printType(),
                "state": _STATE_VALUE[node._state],
                "progress_code": node._progress_code,
                "progress_period": period,
                "progress_time": now - node._time_keeper._start,
                "progress_message": node._progress_msg,
                "params": dict(node._params._params) if with_params else {},
            })
            children = node._children
            if children and not root_only:
                stack.extend((c, node) for c in reversed(children))
        return out

    def print_tree(self, verbose=False):
        """The tree as text: one line per node with its processor, state and progress (a first line says when
        the task is blocked or abandoned; see :meth:`snapshot`)."""
        locked = self._acquire_for_reading()
        try:
            lines = []
            if not locked:
                lines.append(self._abandoned or self.blocked_message() or "Blocked")
            stack = [(self.root, 0)]
            while stack:
                node, depth = stack.pop()
                processor = node.processor.printType()
                line = (f"{'    ' * depth}{node.type}:{node.label}{' [' + processor + ']' if processor else ''} "
                        f"{node.state.name} ({node.progress_code}) {node.progress_msg}").rstrip()
                lines.append(line)
                params = node.params
                if verbose and params:
                    lines += [f"{'    ' * depth}  | {p.printState()}" for p in list(params.values())]
                stack.extend((c, depth + 1) for c in reversed(node.children))
            return "\n".join(lines)
        finally:
            if locked:
                self._lock.release()

    def py_trees_tree(self, unicode=False):
        """The realised py_trees tree (skill nodes and processor composites) drawn by ``py_trees.display``."""
        locked = self._acquire_for_reading()
        try:
            for node in self.nodes():
                b = node.behaviour
                if b is not None:
                    b.name = f"{node.type}:{node.label}"
                    b.feedback_message = f"({node.progress_code}) {node.progress_msg}".rstrip()
            draw = _display.unicode_tree if unicode else _display.ascii_tree
            return draw(self._behaviour, show_status=True)
        finally:
            if locked:
                self._lock.release()

    def __repr__(self):
        return f"Task({self.id}, {self.label}, {self._state.name})"
