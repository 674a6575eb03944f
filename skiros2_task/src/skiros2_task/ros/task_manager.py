"""The SkiROS2 task manager node ``/tm``: the ``AssignTask`` action server ``/tm/task_plan``.

On a goal (``AssignTask.goals``, a PDDL goal text such as ``(skiros:contain skiros:LargeBox-80
skiros:Product-3)``) it collects the skills of the active skill managers, generates the PDDL domain and problem
from the world model (``skiros2_task.core``), plans with pyperplan in a bounded child process and answers the
plan as a skill tree; it executes nothing. Results (reference §6.4):

- ``progress_code 1`` + the reason, goal *aborted*: no skill manager, malformed goal, unsolvable goal, planner
  timeout or memory cap, any error;
- ``progress_code 2`` "No skills to execute.", *succeeded*: the goal already holds;
- ``progress_code 3`` + the task JSON (``SkillHolder.toJson()``), *succeeded*.

A cancel stops the planning at once in every phase (goal expansion and problem generation check it; the planner's
child process is killed) and the goal ends *preempted* (code 1); a new goal preempts the running one the same way,
so the next goal is always served. Feedback messages (code 0) name each phase as it starts.

Parameters (private):
    ~planner_timeout (float, 30.0): seconds before the planner is stopped.
    ~planner_memory_limit (int, 2 GiB): the planner child's address-space cap in bytes (0: none).
    ~workspace_dir (str, ``$ROS_HOME/skiros2_task``): each request gets a folder ``requests/<time>-<pid>-<n>``
        there (``goal.txt``, ``domain.pddl``, ``p01.pddl``, ``plan.txt`` or ``result.txt``; ``latest`` points to
        the newest); the result names it: code 1 and 2 messages end with ``(request files in DIR)``, the task
        JSON of code 3 has the key ``request_dir``.
    ~keep_requests (int, 100): request folders kept (the newest; 0: all).
    ~agents_timeout (float, 5.0): seconds a goal waits for a first skill manager to be discovered.
    ~problem_timeout (float, 10.0): seconds goal parsing, ``forall`` expansion and problem generation may take;
        past it the goal fails with a message saying so.
    ~problem_max_facts (int, 100000): facts (goal, initial state, complements) a problem may have; a goal that
        needs more fails at once with a message saying so.
    ~verbose (bool, false): debug-level SkiROS2 log lines.
"""

from __future__ import annotations

import os
import threading

import skiros2_common.tools.logger as log
from skiros2_task.core.budget import DEFAULT_MAX_FACTS, DEFAULT_PROBLEM_TIMEOUT, Cancelled
from skiros2_task.core.pipeline import CODE_FAILURE, CODE_NO_SKILLS, CODE_TASK, PlanningRequest
from skiros2_task.core.planner import (
    DEFAULT_MEMORY_LIMIT,
    DEFAULT_PLANNER,
    DEFAULT_TIMEOUT,
    PlanningError,
    make_planner,
)
from skiros2_task.core.requests import DEFAULT_KEEP, RequestStore

__all__ = ["CODE_FAILURE", "CODE_NO_SKILLS", "CODE_TASK", "TaskManager", "main"]

_TAG = "task_manager"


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
        workspace: the folder of the request folders (see ``RequestStore``).
        keep_requests: how many request folders are kept.
        agents_timeout: seconds to wait for a first skill manager.
        problem_timeout, max_facts: the budget of goal parsing, expansion and problem generation.
        planner: the planner back end (``pyperplan``, ``fast-downward``).
    """

    def __init__(self, wmi, sli, timeout=DEFAULT_TIMEOUT, memory_limit=DEFAULT_MEMORY_LIMIT, workspace=None,
                 agents_timeout=5.0, action_name="~task_plan", problem_timeout=DEFAULT_PROBLEM_TIMEOUT,
                 max_facts=DEFAULT_MAX_FACTS, planner=DEFAULT_PLANNER, keep_requests=DEFAULT_KEEP):
        import actionlib

        import skiros2_msgs.msg as msgs

        self._msgs = msgs
        self._wmi = wmi
        self._sli = sli
        self.timeout = float(timeout)
        self.memory_limit = int(memory_limit)
        self.problem_timeout = float(problem_timeout)
        self.max_facts = int(max_facts)
        self.planner = planner
        make_planner(planner)  # PlanningError now for an unknown or missing back end, not at the first goal
        self.workspace = os.path.abspath(workspace or default_workspace())
        self.store = RequestStore(self.workspace, keep_requests)
        self.agents_timeout = float(agents_timeout)
        self._logged_skips = set()
        self._request = None
        self._lock = threading.Lock()
        self._stopping = False
        self._server = actionlib.SimpleActionServer(action_name, msgs.AssignTaskAction, execute_cb=self._execute,
                                                    auto_start=False)
        self._server.register_preempt_callback(self._on_preempt)
        self._server.start()
        import rospy

        log.info(_TAG, f"task manager ready: action {rospy.resolve_name(action_name)}, planner {self.planner} "
                       f"(timeout {self.timeout:g} s), problem budget {self.problem_timeout:g} s and "
                       f"{self.max_facts} facts, PDDL files in {self.workspace}")

    # --- action server --------------------------------------------------------------------------
    def _on_preempt(self, reason="cancel requested"):
        log.info(_TAG, f"{reason}: stopping the planning")
        with self._lock:
            if self._request is not None:
                self._request.cancel()

    def _feedback(self, text):
        log.debug(_TAG, text)
        self._server.publish_feedback(self._msgs.AssignTaskFeedback(progress_code=0, progress_message=text))

    def _execute(self, goal):
        author = goal.author or "unknown"
        log.info(_TAG, f"goal received from {author}: {_short(goal.goals)}")
        result = self._msgs.AssignTaskResult()
        try:
            code, message = self.plan(goal.goals, author)
        except Cancelled as exc:
            result.progress_code, result.progress_message = CODE_FAILURE, f"Planning preempted ({exc})."
            log.info(_TAG, f"goal {_short(goal.goals)!r} preempted ({exc})")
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
    def skills(self):
        """Skill label -> the SkillHolders of that label on the active skill managers."""
        skills = {}
        for _name, agent in sorted(self._sli.agents.items()):
            for label, holder in agent.get_skill_list().items():
                skills.setdefault(label, []).append(holder)
        return skills

    def plan(self, goals, author=""):
        """Plans ``goals``; returns ``(progress_code, message)`` (raises ``Cancelled`` on a cancel)."""
        if not self._sli.has_active_agents() and not self._sli.wait_for_agents(self.agents_timeout):
            msg = (f"Planning failed: no skill manager is active (none discovered within {self.agents_timeout:g} "
                   "s); start a skill manager with the skills to plan with")
            log.warn(_TAG, msg)
            return CODE_FAILURE, msg
        folder = self.store.new(goals, author)
        self._feedback(f"request files in {folder}")
        request = PlanningRequest(self._wmi, self.skills(), goals, planner=self.planner, timeout=self.timeout,
                                  memory_limit=self.memory_limit, problem_timeout=self.problem_timeout,
                                  max_facts=self.max_facts, directory=folder, on_phase=self._feedback)
        with self._lock:
            if self._stopping or self._server.is_preempt_requested():
                request.cancel()
            self._request = request
        try:
            outcome = request.run()
        finally:
            with self._lock:
                self._request = None
        if outcome.pdomain is not None:
            for s in outcome.pdomain.skipped:
                text = str(s)
                if text not in self._logged_skips:
                    self._logged_skips.add(text)
                    log.info(_TAG, f"not used for planning: {text}")
        self.store.finish(folder, outcome)
        log.info(_TAG, f"request files: {folder}")
        planning = outcome.times.get("planning", 0.0)
        if outcome.code == CODE_FAILURE:
            log.warn(_TAG, outcome.message)
        elif outcome.code == CODE_NO_SKILLS:
            log.info(_TAG, f"goal {_short(goals)!r} already holds: no skills to execute ({planning:.2f} s)")
        else:
            log.info(_TAG, f"plan found with {len(outcome.steps)} steps in {planning:.2f} s: "
                           + " ".join(str(s) for s in outcome.steps))
        return outcome.code, self.store.result_message(outcome, folder)

    def shutdown(self):
        """Stops a running planning (the node is shutting down)."""
        with self._lock:
            self._stopping = True
            if self._request is not None:
                self._request.cancel()


def _short(text, limit=300):
    text = str(text)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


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
                                  agents_timeout=rospy.get_param("~agents_timeout", 5.0),
                                  problem_timeout=rospy.get_param("~problem_timeout", DEFAULT_PROBLEM_TIMEOUT),
                                  max_facts=rospy.get_param("~problem_max_facts", DEFAULT_MAX_FACTS),
                                  planner=rospy.get_param("~planner", DEFAULT_PLANNER),
                                  keep_requests=rospy.get_param("~keep_requests", DEFAULT_KEEP))

        def shutdown(self):
            self.tm.shutdown()
            self.sli.shutdown()

    return run_node("tm", _Node, argv, expected=(WmException, PlanningError), tag=_TAG)
