"""Tasks: one skill tree with its own blackboard and preemption, ticked by the skill manager.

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

``tick``, ``snapshot`` and ``print_tree`` are called from the ticking thread; ``preempt``, ``pause``, ``resume``
and ``tick_once`` may be called from any thread (they take effect at the next ``tick``).
"""

from __future__ import annotations

import threading
import time
from itertools import islice

from py_trees import display as _display

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import State

from .engine import TaskContext
from .skill import Root, SkillInterface

__all__ = ["Task", "TaskRunner"]

_TAG = "task"
_FINISHED = (State.Success, State.Failure)
_STATE_VALUE = {s: s.value for s in State}
_STATE_VALUE[State.Uninitialized] = State.Idle.value  # SkillProgress knows 1..4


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
        if root._label in ("", "root"):
            root._label = f"task_{self.id}"
        if root._wmi is None:
            root._wmi = wmi
        self.ctx = TaskContext(wmi, instanciator, blackboard)
        self._behaviour = self.ctx.behaviour_of(root)
        self._lock = threading.RLock()
        self._state = State.Idle
        self._preempt_requested = False
        self._paused = False
        self._ticks_allowed = 0
        self.ticks = 0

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

    # --- ticking (the ticker thread) ------------------------------------------------------------
    def tick(self):
        """Ticks the tree once (unless paused or finished) and returns the task's state.

        A pending preemption is applied instead: every running skill is preempted (onPreempt, then onEnd) and
        the task ends with Failure.
        """
        with self._lock:
            if self._state in _FINISHED:
                return self._state
            if self._preempt_requested:
                return self._do_preempt()
            if self._paused:
                if self._ticks_allowed <= 0:
                    return self._state
                self._ticks_allowed -= 1
            try:
                for _ in self._behaviour.tick():
                    pass
            except Exception as exc:  # a failure of the engine itself: end the task, keep the manager alive
                log.error(_TAG, f"task {self.id}: the tree raised {type(exc).__name__}: {exc}")
                self.ctx.record_failure(self.root, f"{type(exc).__name__}: {exc}")
                self._behaviour.stop()
                self.root._setState(State.Failure)
                self.root._setProgress("End", -1)
            self.ticks += 1
            self._state = self.root.state
            if self._state not in (State.Running, State.Success, State.Failure):
                self._state = State.Failure
            return self._state

    def _do_preempt(self):
        self._behaviour.stop()
        if self.root.state is State.Running:
            self.root._setState(State.Failure)
        self._state = self.root.state if self.root.state in _FINISHED else State.Failure
        if self._state is State.Idle:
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
            stack.extend(reversed(node._children))
        return out

    def snapshot(self, with_params=False):
        """The progress of this task's tree: one dict per node with the SkillProgress fields.

        Keys: ``id``, ``parent_id`` (-1 for the root), ``parent_label``, ``type``, ``label``, ``processor``
        (symbol), ``state`` (State value: 1 Success, 2 Failure, 3 Running, 4 Idle), ``progress_code``,
        ``progress_period`` (s), ``progress_time`` (s since start), ``progress_message``, ``params`` (a dict
        key -> Param of the node with ``with_params``, else {}). Also ``task_id``.
        """
        with self._lock:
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
                if children:
                    stack.extend((c, node) for c in reversed(children))
            return out

    def print_tree(self, verbose=False):
        """The tree as text: one line per node with its processor, state and progress."""
        with self._lock:
            lines = []
            stack = [(self.root, 0)]
            while stack:
                node, depth = stack.pop()
                processor = node._children_processor.printType()
                line = (f"{'    ' * depth}{node.type}:{node.label}{' [' + processor + ']' if processor else ''} "
                        f"{node._state.name} ({node._progress_code}) {node._progress_msg}").rstrip()
                lines.append(line)
                if verbose and node._params:
                    lines += [f"{'    ' * depth}  | {p.printState()}" for p in node._params.values()]
                stack.extend((c, depth + 1) for c in reversed(node._children))
            return "\n".join(lines)

    def py_trees_tree(self, unicode=False):
        """The realised py_trees tree (skill nodes and processor composites) drawn by ``py_trees.display``."""
        with self._lock:
            for node in self.nodes():
                b = node._behaviour
                if b is not None:
                    b.name = f"{node.type}:{node.label}"
                    b.feedback_message = f"({node._progress_code}) {node._progress_msg}".rstrip()
            draw = _display.unicode_tree if unicode else _display.ascii_tree
            return draw(self._behaviour, show_status=True)

    def __repr__(self):
        return f"Task({self.id}, {self.label}, {self._state.name})"


class TaskRunner:
    """The tasks of one skill manager: add, tick all, control by id. Thread-safe.

    Args:
        wmi: the world model interface.
        instanciator: the SkillInstanciator.
    """

    def __init__(self, wmi, instanciator):
        self.wmi = wmi
        self.instanciator = instanciator
        self._tasks = {}
        self._lock = threading.RLock()

    def add(self, root, blackboard=None):
        """Creates a Task for ``root`` (or adds a Task) and returns it; its id is ``task.id``."""
        task = root if isinstance(root, Task) else Task(root, self.wmi, self.instanciator, blackboard)
        with self._lock:
            self._tasks[task.id] = task
        return task

    def get(self, task_id):
        with self._lock:
            return self._tasks.get(task_id)

    @property
    def tasks(self):
        """A copy of the dict id -> Task."""
        with self._lock:
            return dict(self._tasks)

    def __len__(self):
        with self._lock:
            return len(self._tasks)

    def _select(self, task_id):
        with self._lock:
            if task_id is None or task_id == -1:
                return list(self._tasks.values())
            task = self._tasks.get(task_id)
            return [task] if task is not None else []

    def preempt(self, task_id=None):
        """Requests preemption of one task (None or -1: all). Returns the ids acted on."""
        tasks = self._select(task_id)
        for t in tasks:
            t.preempt()
        return [t.id for t in tasks]

    def pause(self, task_id=None):
        tasks = self._select(task_id)
        for t in tasks:
            t.pause()
        return [t.id for t in tasks]

    def resume(self, task_id=None):
        tasks = self._select(task_id)
        for t in tasks:
            t.resume()
        return [t.id for t in tasks]

    def tick_once(self, task_id=None):
        tasks = self._select(task_id)
        for t in tasks:
            t.tick_once()
        return [t.id for t in tasks]

    def tick(self, on_tick=None):
        """Ticks every task once; finished tasks are removed after ``on_tick(task)``. Returns ``{id: state}``."""
        with self._lock:
            tasks = list(self._tasks.values())
        states = {}
        for task in tasks:
            states[task.id] = task.tick()
            if on_tick is not None:
                on_tick(task)
            if task.finished:
                with self._lock:
                    self._tasks.pop(task.id, None)
        return states
