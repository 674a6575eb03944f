"""PrimitiveActionClient: any ROS actionlib action as a SkiROS2 primitive skill.

The primitive sends one goal when the skill starts and never blocks a tick afterwards: the actionlib
callbacks (run on rospy's threads) drop the latest feedback and the result into one-slot queues, and each
``execute`` hands what is pending to ``onFeedback`` or ``onDone``. Preempting the skill cancels its goal.

Write a subclass like this (the example skill :mod:`skiros2_std_skills.examples.action_counter` is a
complete one, used by the tests against the ``count_action_server`` node of this package)::

    import actionlib
    from actionlib.msg import TestAction, TestGoal
    from actionlib_msgs.msg import GoalStatus

    from skiros2_common.core.abstract_skill import SkillDescription
    from skiros2_common.core.params import ParamTypes
    from skiros2_std_skills.action_client_primitive import PrimitiveActionClient, goal_status_name


    class CountTo(SkillDescription):
        def createDescription(self):
            self.addParam("Target", 10, ParamTypes.Required)
            self.addParam("Count", int, ParamTypes.Optional)


    class count_to(PrimitiveActionClient):
        def createDescription(self):
            self.setDescription(CountTo(), self.__class__.__name__)

        def buildClient(self):
            return actionlib.SimpleActionClient("count", TestAction)

        def buildGoal(self):
            return TestGoal(goal=self.params["Target"].value)

        def onFeedback(self, msg):
            self.params["Count"].value = msg.feedback
            return self.step(f"Count {msg.feedback}")

        def onDone(self, status, result):
            if status == GoalStatus.SUCCEEDED:
                return self.success(f"Counted to {result.result}")
            return self.fail(f"Counting ended {goal_status_name(status)}: {self.client.get_goal_status_text()}", -1)

A subclass that overrides ``onInit``, ``onStart``, ``onPreempt`` or ``tick`` calls the base method
(``return super().onStart()``); ``execute`` is the dispatcher and is normally left alone.
"""

import queue
import threading

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import State
from skiros2_common.core.primitive import PrimitiveBase

try:  # the module imports without ROS, so that libraries using it can be inspected anywhere
    import rospy
    from actionlib.simple_action_client import SimpleGoalState

    from skiros2_common.ros.actions import send_goal
except ImportError:  # pragma: no cover - ROS is installed wherever the skill runs
    rospy = None
    SimpleGoalState = None
    send_goal = None

__all__ = ["PrimitiveActionClient", "goal_status_name"]

_STATUS_NAMES = {0: "PENDING", 1: "ACTIVE", 2: "PREEMPTED", 3: "SUCCEEDED", 4: "ABORTED", 5: "REJECTED",
                 6: "PREEMPTING", 7: "RECALLING", 8: "RECALLED", 9: "LOST"}
_RECALLED = 8


def goal_status_name(status):
    """The name of an ``actionlib_msgs/GoalStatus`` code, e.g. ``goal_status_name(3) == "SUCCEEDED"``.

    Args:
        status (int): the status code.

    Returns:
        str: the constant's name, or ``"UNKNOWN(<status>)"``.
    """
    return _STATUS_NAMES.get(status, f"UNKNOWN({status})")


def _put_latest(slot, lock, item):
    """Puts ``item`` into the one-slot queue ``slot``, replacing what is there (never blocks)."""
    with lock:
        try:
            slot.get_nowait()
        except queue.Empty:
            pass
        slot.put_nowait(item)


class PrimitiveActionClient(PrimitiveBase):
    """Base class of primitives that run a ROS action: goal from the params, feedback and result to the skill.

    Override:
        buildClient(): return the action client, e.g. ``actionlib.SimpleActionClient("ns", MyAction)``
            (any object with SimpleActionClient's ``wait_for_server``, ``send_goal``, ``cancel_goal``,
            ``get_result`` works).
        buildGoal(): return the goal message, built from ``self.params``.
        onFeedback(msg): called by ``execute`` with the latest feedback; return a State
            (default ``self.step("")``). Write outputs into ``self.params`` here.
        onDone(status, result): called by ``execute`` when the action is done, with the
            ``actionlib_msgs/GoalStatus`` code and the result message; return a State. The default returns
            success with the status and the result as text, whatever the status (as the original SkiROS2
            does): override it to turn ABORTED, REJECTED or PREEMPTED into a failure.

    Class attributes:
        build_client_onstart (bool): True (default): ``buildClient`` runs at every start, so the client may
            depend on the params; False: once, in ``onInit`` (or at the first start when ``onInit`` ran
            before ``rospy.init_node``).
        server_timeout (float): seconds ``onStart`` waits for the action server (default 0.5); an
            unreachable server fails the start with progress code -101.
        cancel_goal_on_end (bool): True (default): when the skill ends while its goal is still active
            (``onFeedback`` returned success or failure), the goal is cancelled; False leaves it running.

    Attributes:
        client: the object ``buildClient`` returned.
        fb, res: the one-slot queues of the current goal (latest feedback message; ``(status, result)``).

    Progress: ``onStart`` failures: -101 (server not reachable, or no ROS node in this process), -102
    (``buildGoal`` returned None). Preempting the skill cancels its goal and succeeds with "Stopped".
    """

    build_client_onstart = True
    server_timeout = 0.5
    cancel_goal_on_end = True

    # --- to override ------------------------------------------------------------------------------
    def buildClient(self):
        """Override: return the action client (e.g. ``actionlib.SimpleActionClient(name, Action)``)."""
        raise NotImplementedError(f"{type(self).__name__} must override buildClient()")

    def buildGoal(self):
        """Override: return the goal message, built from ``self.params``."""
        raise NotImplementedError(f"{type(self).__name__} must override buildGoal()")

    def onFeedback(self, msg):
        """Override: handle the latest feedback message; return a State (default: still running)."""
        return self.step("")

    def onDone(self, status, result):
        """Override: handle the end of the goal; return a State (default: success, whatever the status).

        Args:
            status (int): the ``actionlib_msgs/GoalStatus`` code (RECALLED never reaches here).
            result: the result message (None if the server sent none).
        """
        text = " ".join(str(result).split()) if result is not None else "None"
        return self.success(f"Finished. State: {goal_status_name(status)} Result: {text}")

    # --- helpers --------------------------------------------------------------------------------
    def restart(self, goal, text="Restarting action."):
        """Sends ``goal`` in place of the current one (what is pending is dropped); returns ``step(text)``.

        Use it in ``onFeedback``/``onDone`` (``return self.restart(new_goal)``).
        """
        self._send(goal)
        return self.step(text)

    def get_result_msg(self):
        """The result message of the current goal (None while there is none)."""
        return self.client.get_result()

    def action_name(self):
        """The resolved name of the action (the client's namespace), for messages."""
        client = getattr(self, "client", None)
        ns = getattr(getattr(client, "action_client", None), "ns", None) or getattr(client, "ns", None)
        if ns is None:
            return type(client).__name__
        if rospy is not None and rospy.core.is_initialized():
            return rospy.resolve_name(ns)
        return ns

    def goal_active(self):
        """True while a goal sent by this skill is neither done nor forgotten."""
        client = getattr(self, "client", None)
        if client is None or not getattr(self, "_goal_sent", False):
            return False
        simple_state = getattr(client, "simple_state", None)
        if SimpleGoalState is None or simple_state is None:
            return True
        return simple_state != SimpleGoalState.DONE

    # --- life cycle -----------------------------------------------------------------------------
    def onInit(self):
        """Builds the client once when ``build_client_onstart`` is False (and this process is a ROS node)."""
        self.client = getattr(self, "client", None)
        self._goal_sent = False
        if not self.build_client_onstart and self.client is None and _ros_ready():
            self.client = self.buildClient()
        return True

    def onStart(self):
        """Builds the client (if due), waits ``server_timeout`` s for the server and sends the goal."""
        self._goal_sent = False
        if not _ros_ready():
            return self.startError(f"{self._label or self._type}: this process is not a ROS node "
                                   "(rospy.init_node was not called); the action server is not reachable", -101)
        old = getattr(self, "client", None)
        if self.build_client_onstart or old is None:
            self.client = self.buildClient()
            if old is not None and old is not self.client:
                _stop_client(old)
        if not self.client.wait_for_server(rospy.Duration(self.server_timeout)):
            return self.startError(f"{self.action_name()} server not reachable (waited {self.server_timeout} s): "
                                   "is the action server running?", -101)
        goal = self.buildGoal()
        if goal is None:
            return self.startError(f"{self._label or self._type}: buildGoal() returned None", -102)
        self._send(goal)
        return True

    def execute(self):
        """Pending feedback goes to ``onFeedback``, else a pending result to ``onDone``, else still running."""
        try:
            msg = self.fb.get_nowait()
        except queue.Empty:
            pass
        else:
            return self.onFeedback(msg)
        try:
            status, result = self.res.get_nowait()
        except queue.Empty:
            return self.step("")
        return self.onDone(status, result)

    def onPreempt(self):
        """Cancels this skill's goal (only its own: other clients' goals on the server keep running)."""
        self._cancel()
        return self.success("Stopped")

    def tick(self):
        """One tick; cancels a goal still active when the skill has just ended (see ``cancel_goal_on_end``)."""
        state = super().tick()
        if state in (State.Success, State.Failure) and self.cancel_goal_on_end:
            self._cancel()
        return state

    # --- internals ------------------------------------------------------------------------------
    def _send(self, goal):
        """Sends ``goal`` with callbacks bound to fresh queues: late callbacks of older goals go nowhere."""
        fb, res, lock = queue.Queue(1), queue.Queue(1), threading.Lock()
        self.fb, self.res = fb, res

        def feedback_cb(msg):
            _put_latest(fb, lock, msg)

        def done_cb(status, result):
            if status == _RECALLED:
                log.debug(self._label or self._type, f"{self.action_name()}: goal recalled, result ignored")
                return
            _put_latest(res, lock, (status, result))

        send_goal(self.client, goal, done_cb=done_cb, feedback_cb=feedback_cb)
        self._goal_sent = True

    def _cancel(self):
        if self.goal_active():
            self.client.cancel_goal()


def _ros_ready():
    return rospy is not None and rospy.core.is_initialized()


def _stop_client(client):
    """Unregisters the topics of a client that is replaced (else each start would leave subscribers behind)."""
    inner = getattr(client, "action_client", client)
    stop = getattr(inner, "stop", None)
    if callable(stop):
        try:
            stop()
        except Exception as e:  # a client being dropped must not fail the start of its successor
            log.warn("PrimitiveActionClient", f"stopping the previous action client failed: {e}")
