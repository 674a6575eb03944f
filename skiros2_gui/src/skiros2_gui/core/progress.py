"""Task progress as a screen shows it: the latest state of every node of every task, merged per task.

Skill managers publish a task's whole tree after every tick (``~monitor``, 25 Hz per task). A screen
needs only the newest tree of each task when it repaints, plus, per node, the history of what changed
(state, progress code, message). :class:`ProgressMerger` takes every message as it arrives (any
thread, a few microseconds per node), keeps the newest tree per task and the change history per node,
and hands the tasks changed since the last call to :meth:`ProgressMerger.take_changes` (the GUI calls it
at its repaint rate). Nothing is dropped: a burst of messages, or one message carrying several tasks'
trees (the original skill manager sent those), all end up in the trees.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
import typing

__all__ = ["NodeProgress", "ProgressMerger", "STATE_NAMES", "TaskProgress", "TaskUpdate", "shown_fields", "state_name",
           "time_text"]

SUCCESS, FAILURE, RUNNING, IDLE = 1, 2, 3, 4
STATE_NAMES = {SUCCESS: "Success", FAILURE: "Failure", RUNNING: "Running", IDLE: "Idle"}


def state_name(state):
    return STATE_NAMES.get(state, f"State{state}")


def time_text(seconds):
    """A node's running time as the views show it: tenths of a second for its first 10 s, then whole seconds.

    Each change of a text repaints its row or box; a long-running node's time then changes once a second,
    not ten times (the repaint rate), which is most of the painting while many tasks run."""
    if seconds >= 10 and math.isfinite(seconds):
        return f"{int(seconds)} s"
    return f"{seconds:.1f} s"


def shown_fields(node, lost):
    """What a view draws of a node: ``(label, processor, state, lost, time text, message)``; a view repaints the
    parts of a node whose fields changed."""
    return (node.label, node.processor, node.state, lost, time_text(node.progress_time), node.message)


class NodeProgress(typing.NamedTuple):
    """One node of a task tree at one moment (the fields of ``skiros2_msgs/SkillProgress``).

    A tuple of plain values: thousands are made per second and kept in histories and logs, and tuples of atomic
    values are not tracked by Python's cyclic garbage collector (long collections would stall the GUI).
    """

    robot: str
    task_id: int
    id: int
    parent_id: int
    parent_label: str
    type: str
    label: str
    processor: str
    state: int
    progress_code: int
    progress_period: float
    progress_time: float
    message: str
    params: tuple | None = None   # the parameters' JSON texts, when the manager sends them (debug on)

    @property
    def state_name(self):
        return state_name(self.state)

    def same_progress(self, other):
        return (other is not None and self.state == other.state and self.progress_code == other.progress_code
                and self.message == other.message)

    def to_dict(self):
        return self._asdict()

    @classmethod
    def from_dict(cls, data, robot=None, task_id=None):
        """Rebuilds a node from :meth:`to_dict` (``robot``/``task_id`` fill in what a record leaves out)."""
        values = {k: v for k, v in data.items() if k in cls._fields}
        if robot is not None:
            values.setdefault("robot", robot)
        if task_id is not None:
            values.setdefault("task_id", task_id)
        if isinstance(values.get("params"), list):
            values["params"] = tuple(values["params"])
        return cls(**values)


class HistoryEntry(typing.NamedTuple):
    """One change of a node (what :meth:`TaskProgress.history_of` gives)."""

    wall_time: float
    state: int
    progress_code: int
    progress_time: float
    message: str


@dataclasses.dataclass(slots=True)
class TaskUpdate:
    """What one message changed in one task (see :meth:`ProgressMerger.feed`)."""

    key: tuple
    wall_time: float
    changed: list
    ids: list | None
    title: str
    ended: bool
    nodes: list           # the task's whole tree in this message


class TaskProgress:
    """The newest tree of one task and the change history of its nodes.

    Attributes:
        robot, task_id: identify the task (task ids are per manager).
        nodes: node id -> NodeProgress, root first, parents before children.
        history: node id -> the node's changes, oldest first (at most ``history_limit``), as plain tuples; read
            them with :meth:`history_of`.
        started, updated: wall times of the first and the last message.
        lost: True when the task's manager vanished (or went silent) before the task ended.
        revision: incremented at every change (views compare it to skip repaints).
    """

    __slots__ = ("robot", "task_id", "nodes", "history", "started", "updated", "lost", "revision", "_limit")

    def __init__(self, robot, task_id, history_limit=200):
        self.robot = robot
        self.task_id = task_id
        self.nodes = {}
        self.history = {}
        self.started = None
        self.updated = None
        self.lost = False
        self.revision = 0
        self._limit = history_limit

    @property
    def key(self):
        return (self.robot, self.task_id)

    @property
    def root(self):
        return next(iter(self.nodes.values()), None)

    @property
    def ended(self):
        root = self.root
        return root is not None and abs(root.progress_code) == 1 and root.state in (SUCCESS, FAILURE)

    @property
    def state(self):
        root = self.root
        return root.state if root is not None else IDLE

    @property
    def title(self):
        """``task_12: wait`` -- the root's label and its first skill's label."""
        root = self.root
        if root is None:
            return f"task_{self.task_id}"
        children = [n for n in self.nodes.values() if n.parent_id == root.id]
        names = ", ".join(n.label for n in children[:3]) + (", ..." if len(children) > 3 else "")
        return f"{root.label or 'task_%d' % self.task_id}: {names}" if names else root.label

    def history_of(self, node_id):
        """The change history of a node, oldest first: ``[HistoryEntry]``."""
        return [HistoryEntry._make(e) for e in self.history.get(node_id, ())]

    def children(self, node_id):
        return [n for n in self.nodes.values() if n.parent_id == node_id]

    def apply(self, nodes, wall_time, full=True):
        """Takes one published tree (``full``) or some of its nodes (``full=False``: a log record).

        Returns:
            (changed, ids): the nodes whose progress changed, and the node ids of the tree when its node
            set changed (children expanded or removed; None otherwise).
        """
        if self.started is None:
            self.started = wall_time
        self.updated = wall_time
        changed = []
        ids = [n.id for n in nodes]
        new_ids = None
        if full and nodes and nodes[0].parent_id == -1 and list(self.nodes) != ids:
            # a full tree with a different node set: take its order
            self.nodes = {n.id: self.nodes.get(n.id) for n in nodes}
            new_ids = ids
        for n in nodes:
            old = self.nodes.get(n.id)
            self.nodes[n.id] = n
            if not n.same_progress(old):
                changed.append(n)
                entries = self.history.setdefault(n.id, [])
                # a plain tuple of plain values: the garbage collector stops tracking it (see NodeProgress)
                entries.append((wall_time, n.state, n.progress_code, n.progress_time, n.message))
                if len(entries) > self._limit:
                    del entries[: len(entries) - self._limit]
        self.lost = False
        self.revision += 1
        return changed, new_ids

    def copy(self):
        """A copy for a view: its own node map (the NodeProgress objects are never changed, only replaced); the
        history is shared with the live task (the merger appends to it: read it with :meth:`history_of`)."""
        clone = TaskProgress(self.robot, self.task_id, self._limit)
        clone.nodes = dict(self.nodes)
        clone.history = self.history
        clone.started, clone.updated, clone.lost, clone.revision = self.started, self.updated, self.lost, self.revision
        return clone


class ProgressMerger:
    """Merges progress messages per task (thread-safe; see the module docstring).

    Args:
        history_limit: history entries kept per node.
        keep_finished: ended (or lost) tasks kept for display; the oldest are forgotten.
        clock: wall-clock function (tests and replays pass their own).
    """

    def __init__(self, history_limit=200, keep_finished=30, clock=time.time):
        self._lock = threading.Lock()
        self._tasks = {}          # (robot, task_id) -> TaskProgress, in the order first seen
        self._changed = set()
        self._removed = set()
        self._history_limit = history_limit
        self._keep_finished = keep_finished
        self._clock = clock
        self.messages = 0

    def feed(self, robot, nodes, wall_time=None):
        """Takes the nodes of one progress message (one or several tasks' trees, in order).

        Returns:
            list[TaskUpdate]: per task of the message, the nodes whose state, code or message changed and the
            tree's node ids when they changed (what a task log records).
        """
        wall_time = self._clock() if wall_time is None else wall_time
        updates = []
        with self._lock:
            self.messages += 1
            for task_id, part in _split_by_task(nodes):
                key = (robot, task_id)
                task = self._tasks.get(key)
                if task is not None and task.ended and part[0].parent_id == -1 and abs(part[0].progress_code) != 1:
                    # the manager reuses the id of an ended task for a new one
                    self._forget(key)
                    task = None
                if task is None:
                    task = self._tasks[key] = TaskProgress(robot, task_id, self._history_limit)
                    self._trim()
                changed, ids = task.apply(part, wall_time)
                self._changed.add(key)
                updates.append(TaskUpdate(key, wall_time, changed, ids, task.title, task.ended, part))
        return updates

    def take_changes(self):
        """``(changed, removed)``: copies of the tasks changed since the last call, and the keys forgotten."""
        with self._lock:
            changed = {k: self._tasks[k].copy() for k in self._changed if k in self._tasks}
            removed = set(self._removed)
            self._changed.clear()
            self._removed.clear()
        return changed, removed

    def tasks(self):
        """Copies of every task known now, in the order first seen."""
        with self._lock:
            return [t.copy() for t in self._tasks.values()]

    def get(self, key):
        with self._lock:
            task = self._tasks.get(key)
            return task.copy() if task is not None else None

    def running(self, robot=None):
        """Keys of the tasks not ended and not lost (of one manager, or all)."""
        with self._lock:
            return [k for k, t in self._tasks.items()
                    if not t.ended and not t.lost and (robot is None or t.robot == robot)]

    def mark_lost(self, robot=None, silent_for=None, now=None):
        """Marks running tasks lost: those of ``robot`` (its manager vanished), or those not heard of for
        ``silent_for`` seconds (a manager publishes even paused tasks once a second). Returns the keys."""
        now = self._clock() if now is None else now
        lost = []
        with self._lock:
            for key, task in self._tasks.items():
                if task.ended or task.lost:
                    continue
                if (robot is not None and task.robot == robot) or (
                        silent_for is not None and task.updated is not None and now - task.updated > silent_for):
                    task.lost = True
                    task.revision += 1
                    self._changed.add(key)
                    lost.append(key)
        return lost

    def forget(self, key):
        with self._lock:
            self._forget(key)

    def clear_finished(self):
        """Forgets every ended or lost task."""
        with self._lock:
            for key in [k for k, t in self._tasks.items() if t.ended or t.lost]:
                self._forget(key)

    def _forget(self, key):
        if self._tasks.pop(key, None) is not None:
            self._removed.add(key)
            self._changed.discard(key)

    def _trim(self):
        finished = [k for k, t in self._tasks.items() if t.ended or t.lost]
        for key in finished[: max(0, len(finished) - self._keep_finished)]:
            self._forget(key)


def _split_by_task(nodes):
    """Groups consecutive nodes by task id: [(task_id, [nodes])]."""
    parts = []
    for n in nodes:
        if parts and parts[-1][0] == n.task_id:
            parts[-1][1].append(n)
        else:
            parts.append((n.task_id, [n]))
    return parts
