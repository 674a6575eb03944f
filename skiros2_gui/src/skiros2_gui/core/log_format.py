"""The progress log: the original's text line, include/exclude filters, and task log files.

The Logs tab shows one line per node change in the original's format::

    HH:MM:SS;progress_time;parent_label;parent_id;label;id;State;code;message

With "Save logs" on, every task gets its own file under the chosen folder,
``<YYYY-mm-dd_HH-MM-SS>_<robot>_task<id>_<skill>.jsonl``: a header line, then one JSON record per progress
message that changed the task (the changed nodes with every field, and the tree's node ids when the node set
changed). Files hold every change whatever the view's filters are, so a saved task replays exactly
(:mod:`skiros2_gui.core.replay`).
"""

from __future__ import annotations

import json
import os
import re
import threading
import time

from .progress import NodeProgress

__all__ = ["FORMAT", "LineFilter", "LogFormatError", "TaskLogBook", "format_line", "task_log_name"]

FORMAT = "skiros2_gui.task_log"
VERSION = 1


class LogFormatError(ValueError):
    """A file that is not a task log of this GUI (the message names the file and line)."""


def format_line(node, wall_time):
    """The original's log line of one node change (line breaks in the message become ``\\n``)."""
    clock = time.strftime("%H:%M:%S", time.localtime(wall_time))
    message = node.message.replace("\r", "").replace("\n", "\\n")
    return (f"{clock};{node.progress_time:.3f};{node.parent_label};{node.parent_id};{node.label};{node.id};"
            f"{node.state_name};{node.progress_code};{message}")


class LineFilter:
    """Include/exclude filters: comma-separated substrings matched (case-insensitively) against a node's
    label, message and state name. A node is shown when it matches an include (or there is none) and no
    exclude."""

    def __init__(self, include="", exclude=""):
        self.include = self._split(include)
        self.exclude = self._split(exclude)

    @staticmethod
    def _split(text):
        return [t.strip().lower() for t in (text or "").split(",") if t.strip()]

    def matches(self, node):
        haystack = f"{node.label}\n{node.message}\n{node.state_name}\n{node.type}\n{node.robot}".lower()
        if self.include and not any(t in haystack for t in self.include):
            return False
        return not any(t in haystack for t in self.exclude)


_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def task_log_name(started, robot, task_id, skill):
    """The file name of a task's log (only characters safe in any file system)."""
    stamp = time.strftime("%Y-%m-%d_%H-%M-%S", time.localtime(started))
    robot = _UNSAFE.sub("_", robot.strip("/")) or "robot"
    skill = _UNSAFE.sub("_", skill)[:60].strip("_") or "task"
    return f"{stamp}_{robot}_task{task_id}_{skill}.jsonl"


class TaskLogBook:
    """Writes one log file per task while saving is on (thread-safe).

    Args:
        folder: where the files go (created when the first file is written).
        enabled: saving on or off (see :meth:`set_saving`).

    A write error turns saving off and is reported through ``error`` (text), so the caller can say so.
    """

    def __init__(self, folder, enabled=False):
        self._lock = threading.Lock()
        self._folder = os.path.expanduser(folder)
        self._enabled = bool(enabled)
        self._files = {}        # task key -> open file
        self.paths = {}         # task key -> path of its file
        self.error = ""

    @property
    def folder(self):
        return self._folder

    @property
    def saving(self):
        return self._enabled

    def set_folder(self, folder):
        with self._lock:
            folder = os.path.expanduser(folder)
            if folder != self._folder:
                self._close_all()
                self._folder = folder

    def set_saving(self, enabled):
        with self._lock:
            self._enabled = bool(enabled)
            self.error = ""
            if not enabled:
                self._close_all()

    def record(self, update, nodes_of_task=None):
        """Appends one :class:`~skiros2_gui.core.progress.TaskUpdate` to its task's file.

        Args:
            update: what a message changed.
            nodes_of_task: the task's whole tree (written as the first record of a new file, so a file started
                while the task runs replays from a complete tree).
        """
        if not self._enabled or (not update.changed and update.ids is None):
            return
        with self._lock:
            if not self._enabled:
                return
            try:
                f = self._files.get(update.key)
                first = None
                if f is None:
                    f = self._open(update)
                    first = nodes_of_task
                records = []
                if first:
                    records.append({"t": update.wall_time, "ids": [n.id for n in first],
                                    "nodes": [_node_record(n) for n in first]})
                else:
                    record = {"t": update.wall_time, "nodes": [_node_record(n) for n in update.changed]}
                    if update.ids is not None:
                        record["ids"] = update.ids
                    records.append(record)
                f.write("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records))
                f.flush()
                if update.ended:
                    f.close()
                    del self._files[update.key]
            except OSError as exc:
                self.error = f"Cannot write the task log in {self._folder}: {exc}. Saving is off."
                self._enabled = False
                self._close_all()

    def _open(self, update):
        robot, task_id = update.key
        os.makedirs(self._folder, exist_ok=True)
        path = os.path.join(self._folder, task_log_name(update.wall_time, robot, task_id, update.title))
        f = open(path, "a", encoding="utf-8")  # noqa: SIM115 - kept open while the task runs
        header = {"format": FORMAT, "version": VERSION, "robot": robot, "task_id": task_id, "title": update.title,
                  "started": update.wall_time}
        f.write(json.dumps(header, ensure_ascii=False) + "\n")
        self._files[update.key] = f
        self.paths[update.key] = path
        return f

    def _close_all(self):
        for f in self._files.values():
            try:
                f.close()
            except OSError:
                pass
        self._files.clear()

    def close(self):
        with self._lock:
            self._close_all()


def _node_record(node):
    record = node.to_dict()
    del record["robot"], record["task_id"]
    if record["params"] is None:
        del record["params"]
    return record


def node_from_record(data, robot, task_id, where):
    """Rebuilds a NodeProgress of a log record (``where`` names the file and line for errors)."""
    try:
        return NodeProgress.from_dict(data, robot=robot, task_id=task_id)
    except TypeError as exc:
        raise LogFormatError(f"{where}: a node record lacks a field or has an unknown one ({exc})") from None
