"""Plan steps run on other skill managers: started, followed and stopped over their ROS interface.

The std skill ``task_plan`` runs the steps of its own robot as its children; a step of another robot becomes a
``task_plan_step`` child whose :class:`RemoteStep` starts the skill as a task on that robot's skill manager
(``SkillManagerInterface.execute``), follows the task's progress (``~monitor``) and preempts it when the step is
stopped. Nothing blocks the ticking thread of the manager that runs ``task_plan``: connecting and commanding run
on a worker thread, progress arrives on rospy's threads, :meth:`RemoteStep.poll` only reads.

.. code-block:: python

    step = RemoteStep("/robot_b", holder)     # holder: the SkillHolder of the planned skill
    step.start()
    while (status := step.poll()).state == "running":
        print(status.message)                 # e.g. "/robot_b task 7: wait: Waiting 1.0 s"
    step.stop()                               # preempts the remote task (also before it started)
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from skiros2_common.core.vocabulary import Progress

__all__ = ["RemoteStatus", "RemoteStep", "managers"]

SILENCE = 10.0  # seconds without progress of a started remote task before the step fails
_STATES = {1: "success", 2: "failure", 3: "running", 4: "running"}


class _Managers:
    """The SkillManagerInterfaces of this process, one per manager, with progress dispatched by task id."""

    def __init__(self):
        self._lock = threading.Lock()
        self._interfaces = {}
        self._followers = {}  # (manager, task id) -> callback(TreeProgress)

    def get(self, name, author="task_plan"):
        """The interface of manager ``name`` (created on first use; raises SkillManagerError)."""
        from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface, normalise_manager_name

        name = normalise_manager_name(name)
        with self._lock:
            smi = self._interfaces.get(name)
        if smi is None:
            smi = SkillManagerInterface(name, author)
            smi.set_monitor_cb(lambda msg, n=name: self._dispatch(n, msg))
            with self._lock:
                smi = self._interfaces.setdefault(name, smi)
        return smi

    def follow(self, name, task_id, cb):
        with self._lock:
            self._followers[(name, task_id)] = cb

    def unfollow(self, name, task_id):
        with self._lock:
            self._followers.pop((name, task_id), None)

    def _dispatch(self, name, msg):
        if not msg.progress:
            return
        with self._lock:
            cb = self._followers.get((name, msg.progress[0].task_id))
        if cb is not None:
            cb(msg)


managers = _Managers()


@dataclass(frozen=True)
class RemoteStatus:
    """What a remote step does now: ``state`` ``starting``, ``running``, ``success`` or ``failure``; ``stopped``
    is True when the remote task was preempted (by this step's stop, or by someone on that manager)."""

    state: str
    message: str
    code: int = 0
    stopped: bool = False


def _describe(msg):
    """The root's state and the most telling progress line of a TreeProgress: the deepest running node, or the
    failed node with the most negative message."""
    nodes = list(msg.progress)
    root = nodes[0]
    failed = [p for p in nodes[1:] if p.state == 2 and p.progress_code < 0 and p.progress_message]
    if failed:
        p = failed[-1]
        return root, f"{p.label}: {p.progress_message}", p.progress_code
    running = [p for p in nodes[1:] if p.state == 3]
    p = running[-1] if running else (nodes[1] if len(nodes) > 1 else root)
    return root, f"{p.label}: {p.progress_message}", p.progress_code


class RemoteStep:
    """One planned skill run as a task on another skill manager.

    Args:
        manager: the manager's node name (``/robot_b``).
        holder: the SkillHolder to start (type, implementation, parameters as planned).
        author: the commands' author.
    """

    def __init__(self, manager, holder, author="task_plan"):
        from skiros2_skill.ros.skill_manager_interface import normalise_manager_name

        self.manager = normalise_manager_name(manager)
        self.holder = holder
        self.author = author
        self.task_id = None
        self._lock = threading.Lock()
        self._status = RemoteStatus("starting", f"starting {holder.name} on {self.manager}")
        self._stop = threading.Event()
        self._last_seen = None
        self._worker = None

    def start(self):
        """Connects and starts the remote task on a worker thread; returns at once."""
        self._worker = threading.Thread(target=self._run, name=f"remote {self.holder.name}", daemon=True)
        self._worker.start()

    def _set(self, status):
        with self._lock:
            if self._status.state in ("success", "failure"):
                return
            self._status = status

    def _run(self):
        from skiros2_skill.ros.skill_manager_interface import SkillManagerError

        try:
            smi = managers.get(self.manager, self.author)
        except SkillManagerError as exc:
            self._set(RemoteStatus("failure", str(exc), Progress.SERVER_UNREACHABLE))
            return
        if self._stop.is_set():
            self._set(RemoteStatus("failure", "Stopped before it started", Progress.TASK_PLAN_PREEMPTED, stopped=True))
            return
        tid = smi.execute(skill_list=[self.holder])
        if tid < 0:
            self._set(RemoteStatus("failure", f"{self.manager} refused to start {self.holder.name} (its log says "
                                              "why)", Progress.SERVER_UNREACHABLE))
            return
        self.task_id = tid
        self._last_seen = time.monotonic()
        managers.follow(self.manager, tid, self._on_progress)
        ended = smi.task_progress(tid)
        if ended is not None:
            self._on_root(ended, f"{ended.label}: {ended.progress_message}", ended.progress_code)
        if self._stop.is_set():
            self._preempt(smi)

    def _on_progress(self, msg):
        root, text, code = _describe(msg)
        self._on_root(root, text, code)

    def _on_root(self, root, text, code):
        self._last_seen = time.monotonic()
        where = f"{self.manager} task {self.task_id}"
        if abs(root.progress_code) == 1 and root.state in (1, 2):
            managers.unfollow(self.manager, self.task_id)
            if root.state == 1:
                self._set(RemoteStatus("success", f"{where}: done ({self.holder.name})"))
            else:
                stopped = self._stop.is_set() or "Preempted" in text or "Preempted" in root.progress_message
                self._set(RemoteStatus("failure", f"{where}: {text}", code if code < 0 else -1, stopped))
            return
        self._set(RemoteStatus("running", f"{where}: {text}", code))

    def poll(self):
        """The current :class:`RemoteStatus` (a started task silent for ``SILENCE`` s fails: its manager is lost)."""
        with self._lock:
            status = self._status
        if status.state == "running" and self._last_seen is not None and \
                time.monotonic() - self._last_seen > SILENCE:
            self._set(RemoteStatus("failure", f"{self.manager} task {self.task_id}: no progress for {SILENCE:g} s "
                                              "(the skill manager is lost or blocked)", Progress.SERVER_UNREACHABLE))
            with self._lock:
                status = self._status
        return status

    def stop(self):
        """Preempts the remote task (on a thread: the manager answers once the task ended)."""
        self._stop.set()
        if self.task_id is not None:
            threading.Thread(target=self._preempt, name=f"stop {self.holder.name}", daemon=True).start()

    def _preempt(self, smi=None):
        try:
            (smi or managers.get(self.manager, self.author)).preempt_one(self.task_id)
        except Exception:  # noqa: BLE001 - the manager is gone: its task is gone too
            pass
