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
the ROS side is :class:`SkillManagerNode`.
"""

from __future__ import annotations

import threading
import time

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
from skiros2_common.core.utils import camelize
from skiros2_skill.core import skill_manager as core
from skiros2_skill.core.skill_manager import CommandError, SkillLoadError
from skiros2_skill.core.ticker import DEFAULT_TICK_DEADLINE, DEFAULT_TICK_RATE, Ticker, positive_number

from .progress import ProgressEncoder, i16, tree_progress
from .utils import DeserializationError, SkillHolder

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
    """The ROS side of a SkillManager: services, topics, parameters and discovery (see the module doc).

    Args:
        stop: an Event set when the node is asked to stop (ends the wait for the world model early).
    """

    def __init__(self, stop=None):
        import rospy
        from std_msgs.msg import Bool, Empty

        import skiros2_msgs.msg as msgs
        import skiros2_msgs.srv as srvs
        from skiros2_world_model.ros.world_model_interface import WmException

        from .discovery_interface import DiscoverableNode

        self._rospy = rospy
        self._msgs = msgs
        self._stop = stop if stop is not None else threading.Event()
        self.name = rospy.get_name()
        prefix = rospy.get_param("~prefix", "")
        verbose = rospy.get_param("~verbose", True)
        if verbose:
            log.set_level("debug")
        rate = _positive_param("~tick_rate", DEFAULT_TICK_RATE, "Hz")
        deadline = _positive_param("~tick_deadline", DEFAULT_TICK_DEADLINE, "s")
        base = self.name.rsplit("/", 1)[-1]
        full_name = f"{prefix or 'skiros'}:{base}"
        wmi = self._connect(float(rospy.get_param("~wm_timeout", 60.0)), full_name, WmException)
        self.manager = SkillManager(prefix, full_name, verbose, wmi=wmi, node_name=self.name, tick_rate=rate,
                                    tick_deadline=deadline)
        self.failed = []
        for package in _param_list("~libraries_list"):
            try:
                self.manager.load_skills(package)
            except SkillLoadError as exc:
                self.failed.append(package)
                log.error(_TAG, str(exc))
        for name in _param_list("~primitive_list") + _param_list("~skill_list"):
            try:
                self.manager.add_skill(name)
            except SkillLoadError as exc:
                self.failed.append(name)
                log.error(_TAG, str(exc))
        self._debug = False
        self._encoder = ProgressEncoder(self.name)
        self._monitor_pub = rospy.Publisher("~monitor", msgs.TreeProgress, queue_size=20)
        self._tick_pub = rospy.Publisher("~tick_rate", Empty, queue_size=20)
        self._empty = Empty()
        self._debug_sub = rospy.Subscriber("~set_debug", Bool, self._on_set_debug)
        self.manager.observe_task_progress(self._publish_progress)
        self.manager.observe_tick(self._publish_tick)
        self._command_srv = rospy.Service("~command", srvs.SkillCommand, self._on_command)
        self._get_skills_srv = rospy.Service("~get_skills", srvs.ResourceGetDescriptions, self._on_get_skills)
        self._discovery = DiscoverableNode()
        self._discovery.init_discovery("skill_managers", self.name)
        skills = ", ".join(self.manager.skills) or "none"
        problems = f"; NOT loaded: {', '.join(self.failed)} (see the errors above)" if self.failed else ""
        log.info(_TAG, f"{self.name} ready ({rate:g} Hz), robot {self.manager.robot.id}, skills: {skills}{problems}")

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

    # --- topics ---------------------------------------------------------------------------------
    def _on_set_debug(self, msg):
        debug, changed = bool(msg.data), bool(msg.data) != self._debug
        self._debug = debug   # before the log line: who reads it may rely on the new mode
        if changed:
            log.info(_TAG, "debug on: progress messages carry the parameters of every node" if debug else
                     "debug off")

    def _publish_tick(self):
        try:
            self._tick_pub.publish(self._empty)
        except self._rospy.ROSException:
            pass

    def _publish_progress(self, task):
        pub = self._monitor_pub
        if pub.get_num_connections() == 0:
            return
        try:
            if self._debug:
                pub.publish(tree_progress(task, self.name, with_params=True))
            else:
                pub.publish(self._encoder.message(task))
        except self._rospy.ROSException:
            pass

    # --- services -------------------------------------------------------------------------------
    def _on_get_skills(self, _req):
        import skiros2_msgs.srv as srvs

        return srvs.ResourceGetDescriptionsResponse(list=[h.toMsg() for h in self.manager.skills.values()])

    def _on_command(self, req):
        import skiros2_msgs.srv as srvs

        Request = srvs.SkillCommandRequest
        action = req.action
        author = req.author or "unknown"
        try:
            if action == Request.START:
                if req.execution_id == -1:
                    holders = self._holders(req.skills)
                    tid = self.manager.add_task(holders, author, start=True)
                else:
                    tid = self.manager.execute_task(req.execution_id)
                log.info(_TAG, f"~command start from {author}: task {tid}")
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            if action == Request.PAUSE:
                self.manager.pause(req.execution_id)
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.PREEMPT:
                self.manager.preempt_task(req.execution_id)
                log.info(_TAG, f"~command preempt from {author}: task {req.execution_id}")
                return srvs.SkillCommandResponse(ok=True, execution_id=req.execution_id)
            if action == Request.TICK_ONCE:
                holders = self._holders(req.skills) if req.skills and req.execution_id == -1 else None
                ids = self.manager.tick_once(req.execution_id, holders, author)
                tid = ids[0] if holders else req.execution_id
                return srvs.SkillCommandResponse(ok=True, execution_id=i16(tid))
            log.error(_TAG, f"~command from {author}: unknown action '{action}' (use start, pause, preempt or "
                            "tick_once)")
        except CommandError as exc:
            log.error(_TAG, f"~command {action} from {author} refused: {exc}")
        except Exception as exc:  # a bug must not take the service down
            import traceback

            log.error(_TAG, f"~command {action} from {author} failed: {type(exc).__name__}: {exc}\n"
                            f"{traceback.format_exc()}")
        return srvs.SkillCommandResponse(ok=False, execution_id=-1)

    def _holders(self, descriptions):
        holders = []
        for d in descriptions:
            try:
                params = utils.deserializeParamMap(d.params)
            except DeserializationError as exc:
                raise CommandError(f"skill {d.type}:{d.name}: malformed param JSON: {exc}") from None
            holders.append(SkillHolder(self.name, d.type, d.name, params))
        return holders

    # --- shutdown -------------------------------------------------------------------------------
    def shutdown(self):
        self._discovery.shutdown_discovery()
        self.manager.shutdown()


def main(argv=None):
    """Entry point of ``skill_manager_node``: runs until SIGINT/SIGTERM, then removes its skills and exits."""
    from skiros2_common.ros.node_main import run_node
    from skiros2_world_model.ros.world_model_interface import WmException

    return run_node("skill_mgr", SkillManagerNode, argv, expected=(WmException, ParameterError), tag=_TAG)
