"""Replay of a saved task log (:mod:`skiros2_gui.core.log_format`): the task's tree after each update.

.. code-block:: python

    replay = Replay(TaskLog.load(path))
    replay.seek(0)            # the tree after the first update
    replay.forward()          # one update later
    tree = replay.task        # a TaskProgress, as the live views show it
"""

from __future__ import annotations

import json

from .log_format import FORMAT, LogFormatError, node_from_record
from .progress import TaskProgress

__all__ = ["Replay", "TaskLog"]


class TaskLog:
    """A loaded task log: its header and its updates ``[(wall_time, [NodeProgress], ids or None)]``."""

    def __init__(self, path, header, updates):
        self.path = path
        self.header = header
        self.updates = updates

    @property
    def robot(self):
        return self.header.get("robot", "")

    @property
    def task_id(self):
        return self.header.get("task_id", -1)

    @property
    def title(self):
        return self.header.get("title", "")

    @classmethod
    def load(cls, path):
        """Reads a task log.

        Raises:
            LogFormatError: not a task log, or a malformed line (the message names the file and line).
            OSError: the file cannot be read.
        """
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        if not lines:
            raise LogFormatError(f"{path} is empty: not a task log")
        try:
            header = json.loads(lines[0])
        except ValueError:
            header = None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise LogFormatError(f"{path} is not a task log of the SkiROS2 GUI (its first line is no "
                                 f"{FORMAT} header)")
        robot, task_id = header.get("robot", ""), header.get("task_id", -1)
        updates = []
        for number, line in enumerate(lines[1:], start=2):
            if not line.strip():
                continue
            where = f"{path}:{number}"
            try:
                record = json.loads(line)
            except ValueError as exc:
                if number == len(lines):       # a last line cut short (the GUI stopped while writing)
                    break
                raise LogFormatError(f"{where}: not JSON ({exc})") from None
            if not isinstance(record, dict) or not isinstance(record.get("nodes"), list):
                raise LogFormatError(f"{where}: a record needs a list 'nodes'")
            nodes = [node_from_record(n, robot, task_id, where) for n in record["nodes"]]
            ids = record.get("ids")
            if ids is not None and not isinstance(ids, list):
                raise LogFormatError(f"{where}: 'ids' must be a list")
            updates.append((float(record.get("t", 0.0)), nodes, ids))
        return cls(path, header, updates)


class Replay:
    """Steps through a :class:`TaskLog`: position ``i`` shows the tree after update ``i``."""

    def __init__(self, log, history_limit=200):
        self.log = log
        self._history_limit = history_limit
        self._position = -1
        self._task = TaskProgress(log.robot, log.task_id, history_limit)

    def __len__(self):
        return len(self.log.updates)

    @property
    def position(self):
        return self._position

    @property
    def task(self):
        """The tree at the current position (a TaskProgress)."""
        return self._task

    @property
    def wall_time(self):
        return self.log.updates[self._position][0] if self._position >= 0 else None

    def changed_ids(self):
        """The ids of the nodes the current update changed."""
        if self._position < 0:
            return set()
        return {n.id for n in self.log.updates[self._position][1]}

    def seek(self, position):
        """Moves to ``position`` (clamped to the log); returns the position."""
        position = max(-1, min(position, len(self) - 1))
        if position < self._position:
            self._task = TaskProgress(self.log.robot, self.log.task_id, self._history_limit)
            self._position = -1
        while self._position < position:
            self._position += 1
            wall_time, nodes, ids = self.log.updates[self._position]
            if ids is not None:
                known = self._task.nodes
                self._task.nodes = {i: known.get(i) for i in ids}
            self._task.apply(nodes, wall_time, full=False)
            self._task.nodes = {k: v for k, v in self._task.nodes.items() if v is not None}
        return self._position

    def forward(self):
        return self.seek(self._position + 1)

    def back(self):
        return self.seek(self._position - 1)
