"""The skill manager node of one robot: the ROS side of :class:`skiros2_skill.core.skill_manager.SkillManager`
(reference §5).

Node ``/<robot_name>`` (``rosrun skiros2_skill skill_manager_node __name:=test_robot``, or ``skill_mgr.launch``):

- services ``~get_skills`` (ResourceGetDescriptions), ``~command`` (SkillCommand: start, pause, preempt,
  tick_once; the response carries the execution id acted on);
- topics ``~monitor`` (TreeProgress, one message per task and tick, carrying that task's tree only),
  ``~tick_rate`` (std_msgs/Empty, one per tick loop), ``~set_debug`` (std_msgs/Bool: parameters in the progress);
- discovery: answers ``/skill_managers/discovery`` with its name (``/test_robot``) on ``/skill_managers/description``;
- params ``~prefix``, ``~verbose``, ``~libraries_list``, ``~skill_list``, ``~primitive_list``, ``~tick_rate``
  (Hz, default 25), ``~tick_deadline`` (s one task's tick may hold the others, default 0.1), ``~wm_timeout`` (s to
  wait for the world model at start, default 60).

Programmatic use (tests, other nodes) goes through :class:`SkillManager` (the core manager on the ROS world model);
the ROS side is :class:`SkillManagerNode`, which puts together the progress topics (``progress.py``), the services
(``command_server.py``) and discovery.
"""

from __future__ import annotations

import threading
import time

import skiros2_common.tools.logger as log
from skiros2_common.core.utils import DEFAULT_PREFIX, camelize
from skiros2_skill.core import skill_manager as core
from skiros2_skill.core.skill_manager import CommandError, SkillLoadError
from skiros2_skill.core.ticker import DEFAULT_TICK_DEADLINE, DEFAULT_TICK_RATE, Ticker, positive_number

__all__ = ["CommandError", "ParameterError", "SkillLoadError", "SkillManager", "SkillManagerNode", "Ticker", "camelize",
           "main"]

_TAG = "SkillManager"


class ParameterError(ValueError):
    """A node parameter with a value the node cannot use; the message names it."""


class SkillManager(core.SkillManager):
    """:class:`skiros2_skill.core.skill_manager.SkillManager` with the ROS defaults: ``wmi`` a new cached
    ``WorldModelInterface``, ``node_name`` the name of this ROS node (``rospy.get_name()``). Same arguments."""

    def __init__(self, prefix, agent_name, verbose=True, wmi=None, node_name=None, tick_rate=DEFAULT_TICK_RATE,
                 tick_deadline=DEFAULT_TICK_DEADLINE):
        if wmi is None:
            from skiros2_world_model.ros.world_model_interface import WorldModelInterface

            wmi = WorldModelInterface(agent_name, make_cache=True)
        if node_name is None:
            import rospy

            node_name = rospy.get_name()
        super().__init__(prefix, agent_name, verbose, wmi, node_name, tick_rate, tick_deadline)


def _param_list(name):
    """A list rosparam (also accepts a single name or a YAML/comma list in a string)."""
    import rospy
    import yaml

    value = rospy.get_param(name, [])
    if isinstance(value, str):
        text = value.strip()
        if not text:
            return []
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            value = [v.strip() for v in text.strip("[]").split(",")]
        if isinstance(value, str):
            value = [v.strip() for v in value.split(",")]
    if not isinstance(value, (list, tuple)):
        value = [value]
    return [str(v) for v in value if v is not None and str(v)]


def _positive_param(name, default, unit):
    """A rosparam that must be a finite number > 0."""
    import rospy

    try:
        return positive_number(rospy.get_param(name, default), name, unit)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


class SkillManagerNode:
    """The ROS side of a SkillManager: parameters, the world model connection, the progress topics
    (:class:`~skiros2_skill.ros.progress.ProgressPublisher`), the services
    (:class:`~skiros2_skill.ros.command_server.CommandServer`) and discovery (see the module doc).

    Args:
        stop: an Event set when the node is asked to stop (ends the wait for the world model early).
    """

    def __init__(self, stop=None):
        import rospy

        from skiros2_world_model.ros.world_model_interface import WmException

        from .command_server import CommandServer
        from .discovery_interface import DiscoverableNode
        from .progress import ProgressPublisher

        self._rospy = rospy
        self._stop = stop if stop is not None else threading.Event()
        self.name = rospy.get_name()
        prefix = rospy.get_param("~prefix", "")
        verbose = rospy.get_param("~verbose", True)
        if verbose:
            log.set_level("debug")
        rate = _positive_param("~tick_rate", DEFAULT_TICK_RATE, "Hz")
        deadline = _positive_param("~tick_deadline", DEFAULT_TICK_DEADLINE, "s")
        base = self.name.rsplit("/", 1)[-1]
        full_name = f"{prefix or DEFAULT_PREFIX}:{base}"
        wmi = self._connect(float(rospy.get_param("~wm_timeout", 60.0)), full_name, WmException)
        self.manager = SkillManager(prefix, full_name, verbose, wmi=wmi, node_name=self.name, tick_rate=rate,
                                    tick_deadline=deadline)
        self.failed = self._load(_param_list("~libraries_list"),
                                 _param_list("~primitive_list") + _param_list("~skill_list"))
        self.progress = ProgressPublisher(self.manager, self.name)
        self.commands = CommandServer(self.manager, self.name)  # ~get_skills last: the skills are loaded
        self._discovery = DiscoverableNode()
        self._discovery.init_discovery("skill_managers", self.name)
        skills = ", ".join(self.manager.skills) or "none"
        problems = f"; NOT loaded: {', '.join(self.failed)} (see the errors above)" if self.failed else ""
        log.info(_TAG, f"{self.name} ready ({rate:g} Hz), robot {self.manager.robot.id}, skills: {skills}{problems}")

    def _load(self, packages, skills):
        """Loads the libraries and adds the skills; returns the names that failed (each logged as an error)."""
        failed = []
        for package in packages:
            try:
                self.manager.load_skills(package)
            except SkillLoadError as exc:
                failed.append(package)
                log.error(_TAG, str(exc))
        for name in skills:
            try:
                self.manager.add_skill(name)
            except SkillLoadError as exc:
                failed.append(name)
                log.error(_TAG, str(exc))
        return failed

    def _connect(self, timeout, author, wm_exception):
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        deadline = time.monotonic() + timeout
        while True:
            try:
                return WorldModelInterface(author, make_cache=True, wait_timeout=min(5.0, max(timeout, 0.1)))
            except wm_exception as exc:
                if time.monotonic() >= deadline or self._rospy.is_shutdown() or self._stop.is_set():
                    raise
                log.warn(_TAG, f"waiting for the world model: {exc}")

    def shutdown(self):
        self._discovery.shutdown_discovery()
        self.manager.shutdown()


def main(argv=None):
    """Entry point of ``skill_manager_node``: runs until SIGINT/SIGTERM, then removes its skills and exits."""
    from skiros2_common.ros.node_main import run_node
    from skiros2_world_model.ros.world_model_interface import WmException

    return run_node("skill_mgr", SkillManagerNode, argv, expected=(WmException, ParameterError), tag=_TAG)
