"""PrimitiveActionClient against the real ``count_action_server`` node (actionlib/Test) on a real roscore.

Each test starts its own server (``rosrun skiros2_std_skills count_action_server``) on its own action name and
drives the example skill ``action_counter`` (or a small subclass) through the public primitive life cycle:
``init``, ``reset``, ``start``, ``tick`` until done, ``preempt``.
"""

import time

import actionlib
import actionlib.msg as action_msgs  # the module: pytest would try to collect the Test* message classes
import rospy
from actionlib_msgs.msg import GoalStatus

from skiros2_common.core.abstract_skill import State
from skiros2_std_skills.action_client_primitive import PrimitiveActionClient, goal_status_name
from skiros2_std_skills.examples.action_counter import action_counter


class counter_like(PrimitiveActionClient):
    """action_counter's behaviour, as a base for the test variants below.

    The variants do not subclass action_counter itself: the plugin loader registers leaf classes only, so a
    subclass living in this test module would hide action_counter from the skill engine tests of the session.
    """

    createDescription = action_counter.createDescription
    buildClient = action_counter.buildClient
    buildGoal = action_counter.buildGoal
    onFeedback = action_counter.onFeedback
    onDone = action_counter.onDone


def make(cls=action_counter, **params):
    skill = cls()
    assert skill.init(None) is True
    skill.reset()
    for key, value in params.items():
        skill.specifyParam(key, value)
    return skill


def tick_until_done(skill, timeout=15.0, on_tick=None):
    """Ticks at ~100 Hz until the skill is no longer Running; returns the list of (state, code, msg, Count)."""
    trace = []
    deadline = time.monotonic() + timeout
    state = State.Running
    while state == State.Running:
        assert time.monotonic() < deadline, f"still running after {timeout} s: {trace[-3:]}"
        state = skill.tick()
        count = skill.params["Count"].value if skill.params.hasParam("Count") else None
        trace.append((state, skill.progress_code, skill.progress_msg, count))
        if on_tick is not None and on_tick(skill, trace) is False:
            break
        time.sleep(0.01)
    return trace


def goal_id(skill):
    return skill.client.gh.comm_state_machine.action_goal.goal_id.id


# --- the example skill, end to end --------------------------------------------------------------------
def test_goal_from_params_feedback_into_progress_and_params_result_into_success(count_server):
    server = count_server(rate=40)
    skill = make(Target=6, Server=server.name)
    assert skill.start() == State.Running, skill.progress_msg
    assert (skill.progress_code, skill.progress_msg) == (0, "Start")
    trace = tick_until_done(skill)
    state, code, msg, count = trace[-1]
    assert state == State.Success and msg == "Counted to 6" and count == 6
    assert skill.params["Count"].value == 6
    assert server.wait_log("goal 6 received") and server.wait_log("goal 6 succeeded")
    # progress: one step per tick, feedback shown in the message and written into the Count param
    assert [c for _, c, _, _ in trace] == list(range(1, len(trace) + 1))
    feedback = [(m, n) for _, _, m, n in trace if m.startswith("Count ")]
    assert len(feedback) >= 3, trace
    assert all(m == f"Count {n}/6" for m, n in feedback)
    counts = [n for _, n in feedback]
    assert counts == sorted(counts) and counts[0] < 6
    # ticks without news are plain steps with an empty message
    assert any(m == "" for _, _, m, _ in trace)
    result = server.wait_result(goal_id(skill))
    assert result.status.status == GoalStatus.SUCCEEDED and result.result.result == 6
    assert skill.get_result_msg().result == 6


def test_server_abort_is_a_failure(count_server):
    server = count_server()
    skill = make(Target=-3, Server=server.name)
    assert skill.start() == State.Running
    trace = tick_until_done(skill)
    state, code, msg, _ = trace[-1]
    assert state == State.Failure and code < 0
    assert msg == "Counting ABORTED: cannot count to a negative number"
    assert server.wait_log("goal -3 aborted")


def test_ticks_and_preempt_never_wait_for_the_server(count_server):
    """With the server frozen (SIGSTOP), ticks still return (Running) and so does preempt: nothing in them waits
    for an answer of the server. (Were they to wait, the thread below would never end.)"""
    import os
    import signal
    import threading

    server = count_server(rate=20)
    skill = make(Target=1000, Server=server.name)
    assert skill.start() == State.Running
    tick_until_done(skill, on_tick=lambda s, trace: (s.params["Count"].value or 0) < 1)
    outcome = []

    def ticks_then_preempt():
        outcome.append([skill.tick() for _ in range(20)])
        outcome.append(skill.preempt())

    os.killpg(server.proc.proc.pid, signal.SIGSTOP)
    try:
        worker = threading.Thread(target=ticks_then_preempt, daemon=True)
        worker.start()
        worker.join(30.0)
        assert not worker.is_alive(), "a tick or the preempt waited for the frozen server"
    finally:
        os.killpg(server.proc.proc.pid, signal.SIGCONT)
    assert outcome[0] == [State.Running] * 20 and outcome[1] == State.Success
    result = server.wait_result(goal_id(skill))
    assert result is not None and result.status.status == GoalStatus.PREEMPTED  # the cancel got through later


def test_preempt_cancels_the_goal_on_the_server(count_server):
    server = count_server(rate=20)
    skill = make(Target=1000, Server=server.name)
    assert skill.start() == State.Running
    tick_until_done(skill, on_tick=lambda s, trace: (s.params["Count"].value or 0) < 2)
    assert skill.state == State.Running
    assert skill.preempt() == State.Success
    assert skill.progress_msg == "Stopped"
    result = server.wait_result(goal_id(skill))
    assert result is not None, server.proc.output()
    assert result.status.status == GoalStatus.PREEMPTED  # the server saw the cancel of this goal
    assert 2 <= result.result.result < 1000
    assert server.wait_log("goal 1000 preempted at")


def test_unreachable_server_fails_with_minus_101_and_a_message(ros_node):
    skill = make(Target=3, Server="/nobody_serves_this")
    t0 = time.monotonic()
    assert skill.start() == State.Failure
    waited = time.monotonic() - t0
    assert skill.progress_code == -101
    assert skill.progress_msg.startswith("/nobody_serves_this server not reachable")
    assert waited >= 0.45 and "(waited 0.5 s)" in skill.progress_msg  # the default 0.5 s, and says so


def test_server_timeout_is_a_class_attribute(ros_node):
    class impatient(counter_like):
        server_timeout = 0.1

    skill = make(impatient, Server="/nobody_serves_this_either")
    assert skill.start() == State.Failure and skill.progress_code == -101
    assert "(waited 0.1 s)" in skill.progress_msg


def test_no_ros_node_is_a_clear_start_error(monkeypatch):
    monkeypatch.setattr(rospy.core, "is_initialized", lambda: False)
    skill = make(Target=3)
    assert skill.start() == State.Failure
    assert skill.progress_code == -101 and "not a ROS node" in skill.progress_msg


# --- the class attributes and helpers ----------------------------------------------------------------
def test_client_built_once_when_build_client_onstart_is_false(count_server):
    server = count_server()

    class counter_once(counter_like):
        build_client_onstart = False

        def buildClient(self):
            self.built = getattr(self, "built", 0) + 1
            return actionlib.SimpleActionClient(server.name, action_msgs.TestAction)

    skill = make(counter_once, Target=2)
    assert skill.built == 1 and skill.client is not None  # built in onInit (this process is a node)
    first = skill.client
    for _ in range(2):
        skill.reset()
        skill.specifyParam("Target", 2)
        assert skill.start() == State.Running, skill.progress_msg
        assert tick_until_done(skill)[-1][0] == State.Success
    assert skill.client is first and skill.built == 1


def test_client_rebuilt_at_each_start_by_default(count_server):
    server = count_server()
    skill = make(Target=1, Server=server.name)
    clients = []
    for _ in range(3):
        skill.reset()
        skill.specifyParam("Target", 1)
        skill.specifyParam("Server", server.name)
        assert skill.start() == State.Running, skill.progress_msg
        clients.append(skill.client)
        assert tick_until_done(skill)[-1][0] == State.Success
    assert clients[0] is not clients[1]
    # the replaced client's topics were unregistered: the status topic has two callbacks (the test's client and
    # the skill's current one), not one more per start
    impl = rospy.topics.get_topic_manager().get_subscriber_impl(server.name + "/status")
    assert len(impl.callbacks) == 2


def test_default_on_feedback_and_on_done(count_server):
    server = count_server()

    class minimal(PrimitiveActionClient):
        def createDescription(self):
            from skiros2_std_skills.examples.action_counter import ActionCounter
            self.setDescription(ActionCounter(), self.__class__.__name__)

        def buildClient(self):
            return actionlib.SimpleActionClient(server.name, action_msgs.TestAction)

        def buildGoal(self):
            return action_msgs.TestGoal(goal=self.params["Target"].value)

    skill = make(minimal, Target=3)
    assert skill.start() == State.Running
    trace = tick_until_done(skill)
    assert trace[-1][0] == State.Success
    assert trace[-1][2] == "Finished. State: SUCCEEDED Result: result: 3"
    assert all(m == "" for _, _, m, _ in trace[:-1])  # default onFeedback: step("")
    assert skill.params["Count"].value is None  # nobody wrote it

    skill.reset()
    skill.specifyParam("Target", -1)
    assert skill.start() == State.Running
    # the default onDone succeeds whatever the status (kept from the original; override it)
    assert tick_until_done(skill)[-1][2].startswith("Finished. State: ABORTED")


def test_restart_sends_a_new_goal(count_server):
    server = count_server()

    class twice(counter_like):
        def onStart(self):
            self.rounds = 0
            return super().onStart()

        def onDone(self, status, result):
            self.rounds += 1
            if self.rounds == 1:
                return self.restart(action_msgs.TestGoal(goal=result.result + 2), "again")
            return super().onDone(status, result)

    skill = make(twice, Target=2, Server=server.name)
    assert skill.start() == State.Running
    trace = tick_until_done(skill)
    assert any(m == "again" for _, _, m, _ in trace)
    assert trace[-1][0] == State.Success and trace[-1][2] == "Counted to 4"
    assert skill.get_result_msg().result == 4
    assert server.wait_log("goal 2 succeeded") and server.wait_log("goal 4 succeeded")


def test_ending_early_cancels_the_running_goal(count_server):
    server = count_server(rate=20)

    class good_enough(counter_like):
        def onFeedback(self, msg):
            if msg.feedback >= 2:
                return self.success(f"enough at {msg.feedback}")
            return super().onFeedback(msg)

    skill = make(good_enough, Target=1000, Server=server.name)
    assert skill.start() == State.Running
    trace = tick_until_done(skill)
    assert trace[-1][0] == State.Success and trace[-1][2].startswith("enough at")
    result = server.wait_result(goal_id(skill))
    assert result is not None and result.status.status == GoalStatus.PREEMPTED


def test_leaving_the_goal_running_when_cancel_goal_on_end_is_false(count_server):
    server = count_server(rate=40)

    class fire_and_forget(counter_like):
        cancel_goal_on_end = False

        def onFeedback(self, msg):
            return self.success("sent")

    skill = make(fire_and_forget, Target=5, Server=server.name)
    assert skill.start() == State.Running
    assert tick_until_done(skill)[-1][0] == State.Success
    result = server.wait_result(goal_id(skill))
    assert result is not None and result.status.status == GoalStatus.SUCCEEDED


# --- callback handling, with a scripted client --------------------------------------------------------
class ScriptedClient:
    """Stands in for SimpleActionClient: the test calls the callbacks itself."""

    def __init__(self):
        self.sent, self.cancelled = [], 0
        self.simple_state = 0  # PENDING

    def wait_for_server(self, timeout):
        return True

    def send_goal(self, goal, done_cb=None, feedback_cb=None):
        self.sent.append((goal, done_cb, feedback_cb))

    def cancel_goal(self):
        self.cancelled += 1

    def get_result(self):
        return None


class scripted(counter_like):
    def buildClient(self):
        return ScriptedClient()


def test_latest_feedback_wins_and_recalled_is_ignored(ros_node):
    skill = make(scripted, Target=5)
    assert skill.start() == State.Running
    _, done_cb, feedback_cb = skill.client.sent[0]
    feedback_cb(type("F", (), {"feedback": 1})())
    feedback_cb(type("F", (), {"feedback": 2})())  # replaces 1: the one-slot queue keeps the latest
    assert skill.tick() == State.Running and skill.progress_msg == "Count 2/5"
    assert skill.tick() == State.Running and skill.progress_msg == ""
    done_cb(GoalStatus.RECALLED, None)
    assert skill.tick() == State.Running and skill.progress_msg == ""
    done_cb(GoalStatus.SUCCEEDED, type("R", (), {"result": 5})())
    assert skill.tick() == State.Success and skill.progress_msg == "Counted to 5"


def test_callbacks_of_an_older_goal_are_dropped(ros_node):
    skill = make(scripted, Target=5)
    assert skill.start() == State.Running
    _, old_done, old_feedback = skill.client.sent[0]
    assert skill.restart(action_msgs.TestGoal(goal=7)) == State.Running
    old_feedback(type("F", (), {"feedback": 4})())
    old_done(GoalStatus.SUCCEEDED, type("R", (), {"result": 5})())
    assert skill.tick() == State.Running and skill.progress_msg == ""


def test_goal_status_names():
    assert goal_status_name(GoalStatus.SUCCEEDED) == "SUCCEEDED"
    assert goal_status_name(GoalStatus.LOST) == "LOST"
    assert goal_status_name(42) == "UNKNOWN(42)"
