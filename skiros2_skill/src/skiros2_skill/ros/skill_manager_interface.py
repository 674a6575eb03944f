"""Client of one skill manager (reference §5.4).

.. code-block:: python

    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    robot = SkillManagerInterface("/test_robot", "my_client")
    wait = robot.get_skill("wait")                  # a SkillHolder with the skill's parameters
    wait.ph["Duration"].value = 2.0
    tid = robot.execute(skill_list=[wait])          # task id, -1 on failure
    robot.wait_for_task(tid, timeout=10)            # the root's final SkillProgress (or None)
    robot.preempt_one(tid)

Tasks are followed from ``~monitor``: a task is known from its first progress message until its root ends
(``|progress_code| == 1``). ``task`` is None when no task is known (it never raises: issue #93).
"""

from __future__ import annotations

import collections
import threading
import time

import rospy
from std_msgs.msg import Bool, Empty

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core.utils import with_prefix
from skiros2_common.core.vocabulary import Progress
from skiros2_common.ros.graph import wait_for_subscription

from .progress import DecodedTreeProgress
from .utils import SkillHolder

__all__ = ["SkillManagerError", "SkillManagerInterface"]

_TAG = "SkillManagerInterface"
DEFAULT_WAIT = 10.0
STALE_AFTER = 3.0


class SkillManagerError(Exception):
    """The skill manager is not reachable (the message says which one and what to start)."""


def normalise_manager_name(name):
    """``test_robot`` -> ``/test_robot`` (the names managers have in discovery and in ``skiros:SkillMgr``)."""
    name = str(name).strip()
    return name if name.startswith("/") else "/" + name


def task_ended(root):
    """True if a root SkillProgress says its task ended."""
    return abs(root.progress_code) == Progress.END and root.state in (msgs.SkillProgress.SUCCESS, msgs.SkillProgress.FAILURE)


class SkillManagerInterface:
    """The client of the skill manager node ``manager_name``.

    Args:
        manager_name: the manager's node name, e.g. ``/test_robot`` (a missing leading ``/`` is added).
        author: named as the author of the commands.
        timeout: seconds to wait for the manager's ``get_skills`` service.

    Raises:
        SkillManagerError: the manager did not answer within ``timeout``.
    """

    def __init__(self, manager_name, author="unknown", timeout=DEFAULT_WAIT):
        self._name = normalise_manager_name(manager_name)
        self.author = author
        self._lock = threading.RLock()
        self._active_tasks = {}  # task id -> (last root SkillProgress, monotonic time seen), in the order seen
        self._ended = {}  # task id -> (final root SkillProgress, monotonic time), the last 100
        self._task_events = {}
        self._skill_list = {}
        self._monitor_cb = None
        self._ticks = collections.deque(maxlen=1000)
        try:
            rospy.wait_for_service(self._name + "/get_skills", timeout)
        except rospy.ROSException:
            raise SkillManagerError(f"The skill manager {self._name} did not answer within {timeout:g} s "
                                    f"({self._name}/get_skills). Is it running? Start it with `rosrun skiros2_skill "
                                    f"skill_manager_node __name:={self._name.rsplit('/', 1)[-1]}` or "
                                    f"`roslaunch skiros2 skiros.launch robot_name:={self._name.rsplit('/', 1)[-1]}`."
                                    ) from None
        self._get_skills = rospy.ServiceProxy(self._name + "/get_skills", srvs.ResourceGetDescriptions)
        self._command = rospy.ServiceProxy(self._name + "/command", srvs.SkillCommand)
        self._debug_pub = rospy.Publisher(self._name + "/set_debug", Bool, queue_size=1, latch=True)
        # DecodedTreeProgress: a faster decoder of the same message type (the callbacks get plain TreeProgress)
        self._monitor_sub = rospy.Subscriber(self._name + "/monitor", DecodedTreeProgress, self._on_progress,
                                             queue_size=100)
        self._tick_sub = rospy.Subscriber(self._name + "/tick_rate", Empty, self._on_tick, queue_size=100)
        self.get_skill_list(update=True)
        self.wait_for_monitor(min(timeout, 2.0))

    def wait_for_monitor(self, timeout=2.0):
        """Waits until ``~monitor`` is connected on both ends (progress of tasks started afterwards is not missed).

        Returns:
            True when connected within ``timeout`` seconds.
        """
        return wait_for_subscription(self._monitor_sub, self._name, timeout)

    # --- identity and skills --------------------------------------------------------------------
    @property
    def name(self):
        """The manager's node name (e.g. ``/test_robot``)."""
        return self._name

    @property
    def skills(self):
        """Implementation label -> SkillHolder (as last fetched)."""
        return self.get_skill_list()

    def get_skill_list(self, update=False):
        """Implementation label -> SkillHolder; ``update`` fetches the list from the manager.

        Raises:
            SkillManagerError: the manager does not answer (with ``update``).
        """
        if update:
            try:
                res = self._get_skills()
            except (rospy.ServiceException, rospy.ROSException) as exc:
                raise SkillManagerError(f"{self._name}/get_skills failed: {exc}") from None
            skills = {}
            for s in res.list:
                try:
                    skills[s.name] = SkillHolder(self._name, s.type, s.name, utils.deserializeParamMap(s.params))
                except utils.DeserializationError as exc:
                    log.error(_TAG, f"{self._name}: skill {s.name} has malformed params: {exc}")
            with self._lock:
                self._skill_list = skills
        with self._lock:
            return dict(self._skill_list)

    def get_skill(self, name):
        """A copy of the SkillHolder of the implementation ``name`` (or of the only skill of type ``name``);
        None if the manager has no such skill."""
        skills = self.get_skill_list()
        holder = skills.get(name)
        if holder is None:
            wanted = with_prefix(name)
            matches = [h for h in skills.values() if h.type == wanted]
            holder = matches[0] if len(matches) == 1 else None
        return holder.copy() if holder is not None else None

    # --- commands -------------------------------------------------------------------------------
    def _call(self, action, execution_id, skill_list=None):
        req = srvs.SkillCommandRequest(author=self.author, action=action, execution_id=int(execution_id),
                                       skills=[s.toMsg() for s in skill_list or []])
        try:
            res = self._command(req)
        except (rospy.ServiceException, rospy.ROSException) as exc:
            log.error(_TAG, f"{self._name}/command {action} failed: {exc}")
            return None
        if not res.ok:
            log.error(_TAG, f"{self._name} refused {action} (task {execution_id}); its log says why")
            return None
        return res

    def execute(self, execution_id=-1, skill_list=None, action=srvs.SkillCommandRequest.START):
        """Starts ``skill_list`` as a new task (``execution_id`` -1), or resumes a task.

        Returns:
            int: the task id, or -1 when the manager refused (or is not reachable).
        """
        called = time.monotonic()
        res = self._call(action, execution_id, skill_list)
        if res is None:
            return -1
        tid = res.execution_id
        if tid >= 0:
            with self._lock:
                ended = self._ended.get(tid)
                if ended is not None and ended[1] < called:  # an earlier task that had the same id
                    del self._ended[tid]
                    self._task_events.pop(tid, None)
                self._task_events.setdefault(tid, threading.Event())
        return tid

    def tick_once(self, execution_id=-1, skill_list=None):
        """Ticks a task once more and pauses it (a new task from ``skill_list`` when ``execution_id`` is -1)."""
        return self.execute(execution_id, skill_list, srvs.SkillCommandRequest.TICK_ONCE)

    def _act_on_one(self, action, execution_id, verb):
        """Sends ``action`` for a task (default: the first known one); returns the task id, or -1."""
        if execution_id is None:
            execution_id = self.task
            if execution_id is None:
                log.warn(_TAG, f"{self._name}: no task to {verb}")
                return -1
        res = self._call(action, execution_id)
        return res.execution_id if res is not None else -1

    def preempt_one(self, execution_id=None):
        """Preempts a task (default: the first known one). Returns its id, or -1 (nothing to preempt, refused)."""
        return self._act_on_one(srvs.SkillCommandRequest.PREEMPT, execution_id, "preempt")

    def preempt_all(self):
        return self._call(srvs.SkillCommandRequest.PREEMPT, -1) is not None

    def pause_one(self, execution_id=None):
        """Pauses a task (default: the first known one). Returns its id, or -1."""
        return self._act_on_one(srvs.SkillCommandRequest.PAUSE, execution_id, "pause")

    def pause_all(self):
        return self._call(srvs.SkillCommandRequest.PAUSE, -1) is not None

    def set_debug(self, debug):
        """Progress messages carry the parameters of every node while debug is on (the topic is latched)."""
        deadline = time.monotonic() + 1.0
        while self._debug_pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        self._debug_pub.publish(Bool(data=bool(debug)))

    # --- tasks ----------------------------------------------------------------------------------
    def _prune(self):
        """Drops tasks not heard of for STALE_AFTER s (the manager publishes paused tasks once a second, so
        those are the tasks of a manager that died or restarted)."""
        now = time.monotonic()
        for tid in [t for t, (_, seen) in self._active_tasks.items() if now - seen > STALE_AFTER]:
            del self._active_tasks[tid]

    @property
    def tasks(self):
        """The ids of the tasks known to run (learnt from ``~monitor``)."""
        with self._lock:
            self._prune()
            return list(self._active_tasks)

    @property
    def task(self):
        """The first known running task id, or None."""
        with self._lock:
            self._prune()
            return next(iter(self._active_tasks), None)

    def task_progress(self, task_id):
        """The last root SkillProgress of a task (running or ended), or None."""
        with self._lock:
            entry = self._active_tasks.get(task_id) or self._ended.get(task_id)
            return entry[0] if entry is not None else None

    def wait_for_task(self, task_id, timeout=None):
        """Waits until the task ends; returns its final root SkillProgress, or None on timeout."""
        with self._lock:
            if task_id in self._ended:
                return self._ended[task_id][0]
            event = self._task_events.setdefault(task_id, threading.Event())
        if not event.wait(timeout):
            return None
        with self._lock:
            entry = self._ended.get(task_id)
            return entry[0] if entry is not None else None

    def _on_progress(self, msg):
        if msg.progress:
            root = msg.progress[0]
            tid = root.task_id
            with self._lock:
                if root.parent_id == -1 and task_ended(root):
                    self._active_tasks.pop(tid, None)
                    self._ended.pop(tid, None)
                    self._ended[tid] = (root, time.monotonic())
                    while len(self._ended) > 100:
                        self._ended.pop(next(iter(self._ended)))
                    event = self._task_events.pop(tid, None)
                    if event is not None:
                        event.set()
                else:
                    self._active_tasks[tid] = (root, time.monotonic())
        cb = self._monitor_cb
        if cb is not None:
            try:
                cb(msg)
            except Exception as exc:  # noqa: BLE001 - the client's callback must not stop the monitor
                log.error(_TAG, f"monitor callback raised {type(exc).__name__}: {exc}")

    def forget_tasks(self):
        """Forgets the known tasks (e.g. after the manager restarted)."""
        with self._lock:
            self._active_tasks.clear()

    def set_monitor_cb(self, cb):
        """``cb(TreeProgress)`` for every progress message of this manager; None stops."""
        self._monitor_cb = cb

    # --- tick rate ------------------------------------------------------------------------------
    def _on_tick(self, _msg):
        self._ticks.append(time.monotonic())

    def get_tick_rate(self):
        """The manager's tick loops per second, from the last ``~tick_rate`` messages (0 when it is idle)."""
        now = time.monotonic()
        ticks = [t for t in list(self._ticks) if now - t <= 1.0]  # the last second
        if len(ticks) < 2 or ticks[-1] == ticks[0]:
            return 0.0
        return (len(ticks) - 1) / (ticks[-1] - ticks[0])

    def shutdown(self):
        """Stops following the manager."""
        for handle in (self._monitor_sub, self._tick_sub, self._debug_pub):
            try:
                handle.unregister()
            except Exception:  # noqa: BLE001,S110 - already unregistered
                pass
        self._monitor_cb = None

    def __repr__(self):
        return f"SkillManagerInterface({self._name}, {len(self._skill_list)} skills, tasks {self.tasks})"
