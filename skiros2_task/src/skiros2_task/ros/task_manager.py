"""The SkiROS2 task manager node ``/tm``: the ``AssignTask`` action server ``/tm/task_plan``.

On a goal (``AssignTask.goals``, a PDDL goal text such as ``(skiros:contain skiros:LargeBox-80
skiros:Product-3)``) it collects the skills of the active skill managers, generates the PDDL domain and problem
from the world model (``skiros2_task.core``), plans with pyperplan in a bounded child process and answers the
plan as a skill tree; it executes nothing. Results (reference §6.4):

- ``progress_code 1`` + the reason, goal *aborted*: no skill manager, malformed goal, unsolvable goal, planner
  timeout or memory cap, any error;
- ``progress_code 2`` "No skills to execute.", *succeeded*: the goal already holds;
- ``progress_code 3`` + the task JSON (``SkillHolder.toJson()``), *succeeded*.

A cancel stops the planning (the planner's child process is killed) and the goal ends *preempted* (code 1).

Parameters (private):
    ~planner_timeout (float, 30.0): seconds before the planner is stopped.
    ~planner_memory_limit (int, 2 GiB): the planner child's address-space cap in bytes (0: none).
    ~workspace_dir (str, ``$ROS_HOME/skiros2_task``): where ``domain.pddl`` and ``p01.pddl`` are written; the
        last ones are kept there for debugging.
    ~agents_timeout (float, 5.0): seconds a goal waits for a first skill manager to be discovered.
    ~verbose (bool, false): debug-level SkiROS2 log lines.
"""

from __future__ import annotations

import os
import threading
import time

import skiros2_common.tools.logger as log
from skiros2_task.core.domain import DomainError, generate_domain
from skiros2_task.core.goals import GoalError
from skiros2_task.core.plan_to_task import TaskError, plan_to_task
from skiros2_task.core.planner import DEFAULT_MEMORY_LIMIT, DEFAULT_TIMEOUT, PlanningError, PyperplanPlanner
from skiros2_task.core.problem import generate_problem

__all__ = ["CODE_FAILURE", "CODE_NO_SKILLS", "CODE_TASK", "TaskManager", "main"]

_TAG = "task_manager"
CODE_FAILURE = 1
CODE_NO_SKILLS = 2
CODE_TASK = 3


class _Cancelled(Exception):
    """The goal was cancelled before or while planning."""


def default_workspace():
    """``$ROS_HOME/skiros2_task`` (``~/.ros/skiros2_task`` when ROS_HOME is unset)."""
    import rospkg

    return os.path.join(rospkg.get_ros_home(), "skiros2_task")


class TaskManager:
    """The action server and the planning pipeline (one goal at a time).

    Args:
        wmi: a WorldModelInterface.
        sli: a SkillLayerInterface (the skill managers and their skills).
        timeout, memory_limit: the planner's bounds.
        workspace: the folder of the PDDL files.
        agents_timeout: seconds to wait for a first skill manager.
    """

    def __init__(self, wmi, sli, timeout=DEFAULT_TIMEOUT, memory_limit=DEFAULT_MEMORY_LIMIT, workspace=None,
                 agents_timeout=5.0, action_name="~task_plan"):
        import actionlib

        import skiros2_msgs.msg as msgs

        self._msgs = msgs
        self._wmi = wmi
        self._sli = sli
        self.timeout = float(timeout)
        self.memory_limit = int(memory_limit)
        self.workspace = os.path.abspath(workspace or default_workspace())
        self.agents_timeout = float(agents_timeout)
        self._logged_skips = set()
        self._planner = None
        self._lock = threading.Lock()
        self._cancelled = threading.Event()
        self._server = actionlib.SimpleActionServer(action_name, msgs.AssignTaskAction, execute_cb=self._execute,
                                                    auto_start=False)
        self._server.register_preempt_callback(self._on_preempt)
        self._server.start()
        import rospy

        log.info(_TAG, f"task manager ready: action {rospy.resolve_name(action_name)}, planner timeout {self.timeout:g} s, "
                       f"PDDL files in {self.workspace}")

    # --- action server --------------------------------------------------------------------------
    def _on_preempt(self, reason="cancel requested"):
        log.info(_TAG, f"{reason}: stopping the planning")
        self._cancelled.set()
        with self._lock:
            if self._planner is not None:
                self._planner.cancel()

    def _execute(self, goal):
        self._cancelled.clear()
        author = goal.author or "unknown"
        log.info(_TAG, f"goal received from {author}: {goal.goals}")
        result = self._msgs.AssignTaskResult()
        try:
            code, message = self.plan(goal.goals)
        except _Cancelled:
            result.progress_code, result.progress_message = CODE_FAILURE, "Planning preempted."
            log.info(_TAG, f"goal {goal.goals!r} preempted")
            self._server.set_preempted(result, result.progress_message)
            return
        except Exception as exc:  # anything else: the goal fails with the reason, the node goes on
            code, message = CODE_FAILURE, f"Planning failed: {type(exc).__name__}: {exc}"
            log.error(_TAG, message)
        if self._server.is_preempt_requested():
            result.progress_code, result.progress_message = CODE_FAILURE, "Planning preempted."
            self._server.set_preempted(result, result.progress_message)
            return
        result.progress_code, result.progress_message = code, message
        if code == CODE_FAILURE:
            self._server.set_aborted(result, message)
        else:
            self._server.set_succeeded(result)

    # --- planning -------------------------------------------------------------------------------
    def _check_cancel(self):
        if self._cancelled.is_set():
            raise _Cancelled()

    def skills(self):
        """Skill label -> the SkillHolders of that label on the active skill managers."""
        skills = {}
        for _name, agent in sorted(self._sli.agents.items()):
            for label, holder in agent.get_skill_list().items():
                skills.setdefault(label, []).append(holder)
        return skills

    def plan(self, goals):
        """Plans ``goals``; returns ``(progress_code, message)`` (raises ``_Cancelled`` on a cancel)."""
        if not self._sli.has_active_agents() and not self._sli.wait_for_agents(self.agents_timeout):
            msg = (f"Planning failed: no skill manager is active (none discovered within {self.agents_timeout:g} "
                   "s); start a skill manager with the skills to plan with")
            log.warn(_TAG, msg)
            return CODE_FAILURE, msg
        skills = self.skills()
        self._check_cancel()
        try:
            pdomain = generate_domain(self._wmi)
        except DomainError as exc:
            msg = f"Planning failed: the domain cannot be generated from the world model: {exc}"
            log.error(_TAG, msg)
            return CODE_FAILURE, msg
        for s in pdomain.skipped:
            text = str(s)
            if text not in self._logged_skips:
                self._logged_skips.add(text)
                log.info(_TAG, f"not used for planning: {text}")
        self._check_cancel()
        try:
            task = generate_problem(self._wmi, pdomain, goals)
        except GoalError as exc:
            msg = f"Planning failed: invalid goal {goals!r}: {exc}"
            log.warn(_TAG, msg)
            return CODE_FAILURE, msg
        planner = PyperplanPlanner(timeout=self.timeout, memory_limit=self.memory_limit, directory=self.workspace)
        with self._lock:
            self._planner = planner
        if self._cancelled.is_set():
            planner.cancel()
        start = time.monotonic()
        try:
            steps = planner.plan(task)
        except PlanningError as exc:
            if exc.reason == "cancelled":
                raise _Cancelled() from None
            msg = f"Planning failed ({exc.reason}) for goal {goals!r}: {exc}"
            log.warn(_TAG, msg)
            return CODE_FAILURE, msg
        finally:
            with self._lock:
                self._planner = None
        elapsed = time.monotonic() - start
        log.info(_TAG, f"PDDL files of the last goal: {self.workspace}/domain.pddl, "
                       f"{self.workspace}/{task.problem.name}.pddl")
        if not steps:
            log.info(_TAG, f"goal {goals!r} already holds: no skills to execute ({elapsed:.2f} s)")
            return CODE_NO_SKILLS, "No skills to execute."
        try:
            tree, text = plan_to_task(steps, task, skills)
        except TaskError as exc:
            msg = f"Planning failed: the plan cannot become a task: {exc}"
            log.error(_TAG, msg)
            return CODE_FAILURE, msg
        log.info(_TAG, f"plan found with {len(steps)} steps in {elapsed:.2f} s: "
                       + " ".join(str(s) for s in steps))
        return CODE_TASK, text

    def shutdown(self):
        """Stops a running planning (the node is shutting down)."""
        self._cancelled.set()
        with self._lock:
            if self._planner is not None:
                self._planner.cancel()


def main(argv=None):
    """Entry point of ``task_manager_node``: runs until SIGINT/SIGTERM."""
    import rospy

    from skiros2_common.ros.node_main import run_node
    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface
    from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface

    class _Node:
        def __init__(self, _stop):
            if rospy.get_param("~verbose", False):
                log.set_level("debug")
            name = rospy.get_name().lstrip("/")
            self.sli = SkillLayerInterface(name)
            self.tm = TaskManager(WorldModelInterface(name), self.sli,
                                  timeout=rospy.get_param("~planner_timeout", DEFAULT_TIMEOUT),
                                  memory_limit=rospy.get_param("~planner_memory_limit", DEFAULT_MEMORY_LIMIT),
                                  workspace=rospy.get_param("~workspace_dir", "") or None,
                                  agents_timeout=rospy.get_param("~agents_timeout", 5.0))

        def shutdown(self):
            self.tm.shutdown()
            self.sli.shutdown()

    return run_node("tm", _Node, argv, expected=(WmException,), tag=_TAG)
