"""The skill manager of one robot, without ROS: loads skill libraries, registers the robot and its skills in the
world model, runs tasks (skill trees) at a fixed rate (reference §5).

.. code-block:: python

    from skiros2_world_model.core.local_world_model_interface import LocalWorldModelInterface
    from skiros2_skill.core.skill_manager import SkillManager

    manager = SkillManager("skiros", "skiros:test_robot", wmi=LocalWorldModelInterface(), node_name="/test_robot")
    manager.load_skills("skiros2_std_skills")
    wait = manager.add_skill("wait").copy()
    wait.ph["Duration"].value = 0.5
    tid = manager.add_task([wait], start=True)
    manager.wait_task(tid, timeout=5)            # State.Success
    manager.shutdown()

The ROS node (``skiros2_skill.ros.skill_manager``) serves it over ROS; its ``SkillManager`` is this class with the
ROS defaults (a cached ``WorldModelInterface``, the node's name).

Every task has its own blackboard, whose ``Robot`` is this manager's robot element: grounding never picks the
robot of another manager sharing the world model. One ticker thread ticks every task; a task that is started
(or preempted) is ticked at once, without waiting for the next period. A task whose tick blocks is left to its
own thread after the tick deadline and reported as blocked, while the others go on (``ticker.py``).

The manager puts together: ``robot_registration`` (its robot in the world model), ``skill_registry`` (libraries,
skills, their elements and class chain), ``task_builder`` (SkillHolders -> a task tree, refusing bad commands)
and ``task_table`` (the tasks by id, the commands on them, the ticking).
"""

from __future__ import annotations

import copy

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import State
from skiros2_common.core.utils import DEFAULT_PREFIX

from .instanciator import SkillInstanciator
from .robot_registration import register_robot
from .skill_registry import SkillLoadError, SkillRegistry
from .task import Task
from .task_builder import CommandError, TaskBuilder
from .task_table import PREEMPT_WAIT, TaskTable
from .ticker import DEFAULT_TICK_DEADLINE, DEFAULT_TICK_RATE

__all__ = ["CommandError", "SkillLoadError", "SkillManager"]

_TAG = "SkillManager"


class SkillManager:
    """Skills and tasks of one robot (reference §5).

    Args:
        prefix: the ontology prefix of the robot individual ("" = the world model's default, ``skiros``).
        agent_name: the robot's full name, e.g. ``skiros:test_robot`` (the template individual and the label of
            the robot element).
        verbose: log each loaded library and skill.
        wmi: the world model interface (an implementation of ``WorldModelAbstractInterface``: the ROS
            ``WorldModelInterface``, or ``LocalWorldModelInterface`` in-process). Required.
        node_name: the name clients reach the manager by (default ``/<name>`` of ``agent_name``, e.g.
            ``/test_robot``; the ROS node passes its own name): written to the robot's ``skiros:SkillMgr`` and
            used by discovery, so that ``SkillLayerInterface.get_agent(robot_element)`` finds this manager.
        tick_rate: ticks per second (default 25).
        tick_deadline: seconds one task's tick may take before the other tasks are ticked without waiting for it
            (on a new ticker thread); such a task is reported as blocked in its progress (default 0.1).

    Raises:
        TypeError: no ``wmi``.
        WmException: the world model is not reachable, or refused the robot.
    """

    def __init__(self, prefix, agent_name, verbose=True, wmi=None, node_name=None, tick_rate=DEFAULT_TICK_RATE,
                 tick_deadline=DEFAULT_TICK_DEADLINE):
        if wmi is None:
            raise TypeError("SkillManager needs a world model interface (wmi=...); "
                            "skiros2_skill.ros.skill_manager.SkillManager connects to the ROS world model itself")
        if node_name is None:
            node_name = "/" + agent_name.rsplit(":", 1)[-1]
        self._prefix = prefix or DEFAULT_PREFIX
        self._agent_name = agent_name
        self._node_name = node_name
        self._wmi = wmi
        self._wmi.set_default_prefix(self._prefix)
        self._instanciator = SkillInstanciator(self._wmi)
        self._table = TaskTable(tick_rate, tick_deadline)
        self._shutdown = False
        self._robot = register_robot(self._wmi, agent_name, node_name)
        self._registry = SkillRegistry(self._wmi, self._instanciator, node_name, self._robot.id, verbose)
        self._builder = TaskBuilder(self._wmi, self._instanciator, self._registry.skills, node_name)
        self._table.ticker.start()

    # --- properties -----------------------------------------------------------------------------
    @property
    def name(self):
        """The node name clients use (e.g. ``/test_robot``)."""
        return self._node_name

    @property
    def agent_name(self):
        """The robot's full name (e.g. ``skiros:test_robot``)."""
        return self._agent_name

    @property
    def robot(self):
        """A copy of the robot element."""
        return copy.deepcopy(self._robot)

    @property
    def skills(self):
        """Implementation label -> SkillHolder of every loaded skill."""
        return dict(self._registry.skills)

    @property
    def skill_elements(self):
        """Implementation label -> id of its skill element in the world model."""
        return dict(self._registry.skill_elements)

    @property
    def instanciator(self):
        return self._instanciator

    @property
    def wmi(self):
        return self._wmi

    @property
    def tick_rate(self):
        return self._table.ticker.rate

    @tick_rate.setter
    def tick_rate(self, rate):
        self._table.ticker.rate = rate

    @property
    def ticker(self):
        """The Ticker (its ``loops``, ``restarts`` and ``detached`` counters)."""
        return self._table.ticker

    @property
    def task_table(self):
        """The TaskTable (the tasks, the commands on them, the ticking)."""
        return self._table

    @property
    def tasks(self):
        """Task id -> Task of the tasks that run (or are paused)."""
        return self._table.tasks

    def has_tasks(self):
        return self._table.has_tasks()

    # --- skills ---------------------------------------------------------------------------------
    def load_skills(self, package):
        """Loads a skill library (a Python package). Returns the names of the classes found.

        Raises:
            SkillLoadError: the package cannot be imported.
        """
        return self._registry.load_library(package)

    def add_skill(self, name):
        """Creates the implementation ``name``, registers it in the world model and returns its SkillHolder.

        Returns None (with a warning) when its ``onInit`` refused to load.

        Raises:
            SkillLoadError: no loaded library has that implementation, or it fails to initialise.
        """
        return self._registry.add_skill(name)

    add_primitive = add_skill

    def get_skill(self, name):
        """The SkillHolder of an implementation label, or None."""
        return self._registry.get(name)

    # --- tasks ----------------------------------------------------------------------------------
    def add_task(self, skills, author="", start=False):
        """Creates a task from a list of SkillHolders (children of a new Root, run in sequence).

        Params of the holders become the defaults of the nodes (so the blackboard does not override them);
        missing ones keep the description's defaults. The task is paused until :meth:`execute_task`
        (unless ``start``).

        Returns:
            int: the task id.

        Raises:
            CommandError: no skills, an unknown skill or parameter, a value of the wrong type.
        """
        if self._shutdown:
            raise CommandError("the skill manager is shutting down")
        blackboard = self._builder.blackboard(self._robot)
        root = self._builder.build(skills, blackboard)
        return self._table.add(Task(root, self._wmi, self._instanciator, blackboard), author, start)

    def execute_task(self, task_id, sim=False, track_params=None):
        """Starts (or resumes) a task. ``sim`` and ``track_params`` are accepted for the original's signature.

        Raises:
            CommandError: no such task.
        """
        if sim:
            raise CommandError("simulated execution is not supported")
        return self._table.resume(task_id)

    def start(self, skills, author="", task_id=-1):
        """``~command start``: a new task from ``skills`` (task_id -1), else resume the task. Returns its id."""
        if task_id == -1:
            return self.add_task(skills, author, start=True)
        return self.execute_task(task_id)

    def pause(self, task_id=-1):
        """Stops ticking a task (-1: all), keeping its state. Returns the ids acted on."""
        return self._table.pause(task_id)

    def tick_once(self, task_id=-1, skills=None, author=""):
        """Ticks a task exactly once more and pauses it; with ``skills``, a new task gets its first tick.

        Returns:
            list[int]: the ids acted on.
        """
        if skills:
            task_id = self.add_task(skills, author)
        return self._table.tick_once(task_id)

    def preempt_task(self, task_id=-1, wait=PREEMPT_WAIT):
        """Preempts a task (-1: all): every running skill gets onPreempt and onEnd; the task ends with Failure.

        Blocks until the preempted tasks ended (at most ``wait`` seconds). A task whose tick is blocked in a skill
        is interrupted (``Task.interrupt``: the skill gets TaskInterrupted at its next Python instruction, then
        onPreempt and onEnd); one whose tick still has not returned after ``wait`` is abandoned: it is reported
        ended (Failure) and forgotten, and its thread is left to the skill. Returns the ids acted on.
        """
        return self._table.preempt(task_id, wait)

    preempt = preempt_task

    def wait_task(self, task_id, timeout=None) -> State | None:
        """Waits until a task ends (or ended recently); returns its final state (None on timeout).

        Raises:
            CommandError: no such task.
        """
        return self._table.wait(task_id, timeout)

    def print_task(self, task_id):
        """The task's tree as text."""
        return self._table.print_tree(task_id)

    def clear_tasks(self):
        """Preempts and forgets every task."""
        self._table.clear()

    # --- observers ------------------------------------------------------------------------------
    def observe_task_progress(self, callback):
        """``callback(task)`` after each tick of a task (the final one included), and once a second for a paused
        task, on the ticker thread."""
        self._table.observe_progress(callback)

    def observe_tick(self, callback):
        """``callback()`` after each tick loop over all tasks, on the ticker thread."""
        self._table.observe_tick(callback)

    # --- shutdown -------------------------------------------------------------------------------
    def shutdown(self, remove_skills=True):
        """Preempts every task, stops the ticker and removes this manager's skills from the world model."""
        if self._shutdown:
            return
        self._shutdown = True
        ticker = self._table.ticker
        if self._table.has_tasks() and ticker.alive():
            self._table.preempt(-1, wait=3.0)
        ticker.stop()
        if remove_skills:
            if hasattr(self._wmi, "wait_timeout"):
                self._wmi.wait_timeout = 0.5  # the world model may be shutting down too (roslaunch)
            if not self._registry.remove_all():
                log.warn(_TAG, "the world model is not reachable: the skills stay registered (they are removed "
                               "when this manager starts again)")
        log.info(_TAG, f"{self._node_name}: shut down")
