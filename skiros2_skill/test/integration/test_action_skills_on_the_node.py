"""Action skills (``PrimitiveActionClient``, the std library's ``action_counter`` example) on real skill manager nodes
against real action servers:

- in a freshly started skill-manager process the first task connects to the action server cold (no connection of
  that process existed) and runs to success;
- two tasks of the same action skill on one manager, served by an action server that runs CONCURRENT goals
  (``lib/concurrent_count_server.py``, an ``actionlib.ActionServer``): stopping one task cancels exactly its own goal
  (the server publishes that goal PREEMPTED and logs one cancel, while the other goal was active) and the other
  goal runs on to success.
"""

import json
import os
import re
import sys
import threading

import pytest

COUNT_SERVER = "/claims_count"
CONCURRENT_SERVER = "/claims_concurrent"
PREEMPTED, SUCCEEDED = 2, 3  # actionlib_msgs/GoalStatus
SUCCESS, FAILURE = 1, 2      # SkillProgress


def param(key, type_, *values):
    import skiros2_msgs.msg as msgs

    return msgs.Param(param=json.dumps({"key": key, "type": type_, "values": list(values)}))


def counter(target, server):
    import skiros2_msgs.msg as msgs

    return msgs.ResourceDescription(type="skiros:ActionCounter", name="action_counter",
                                    params=[param("Target", "int", target), param("Server", "str", server)])


def start_task(manager_name, *skills):
    import rospy

    import skiros2_msgs.srv as srvs

    res = rospy.ServiceProxy(manager_name + "/command", srvs.SkillCommand)(
        srvs.SkillCommandRequest(author="action claims tests", action="start", execution_id=-1, skills=list(skills)))
    assert res.ok and res.execution_id >= 0, f"{manager_name} refused {skills}"
    return res.execution_id


def preempt_task(manager_name, tid):
    import rospy

    import skiros2_msgs.srv as srvs

    return rospy.ServiceProxy(manager_name + "/command", srvs.SkillCommand)(
        srvs.SkillCommandRequest(author="action claims tests", action="preempt", execution_id=tid)).execution_id


def counter_node(monitor, end):
    return monitor.node(end, "action_counter")


def progress_of(monitor, *tids):
    """The last progress of ``action_counter`` in each task (for failure messages)."""
    last = {}
    for tid in tids:
        msgs = monitor.by_task.get(tid)
        node = counter_node(monitor, msgs[-1]) if msgs else None
        last[tid] = (node.state, node.progress_code, node.progress_message) if node is not None else None
    return last


class ActionWatch:
    """The feedback and results an action server publishes, by goal id (subscribed before any goal is sent)."""

    def __init__(self, name, server_node):
        import rospy
        from actionlib.msg import TestActionFeedback, TestActionResult

        from skiros2_common.ros.graph import wait_for_subscription

        self.feedback = {}  # goal id -> last feedback
        self.results = {}   # goal id -> TestActionResult
        self._cond = threading.Condition()
        self._subs = [rospy.Subscriber(name + "/feedback", TestActionFeedback, self._on_feedback, queue_size=100),
                      rospy.Subscriber(name + "/result", TestActionResult, self._on_result, queue_size=100)]
        for sub in self._subs:
            assert wait_for_subscription(sub, server_node, 10.0), f"{sub.resolved_name} did not connect"

    def _on_feedback(self, msg):
        with self._cond:
            self.feedback[msg.status.goal_id.id] = msg.feedback.feedback
            self._cond.notify_all()

    def _on_result(self, msg):
        with self._cond:
            self.results[msg.status.goal_id.id] = msg
            self._cond.notify_all()

    def wait(self, predicate, timeout=20.0):
        with self._cond:
            return self._cond.wait_for(predicate, timeout)

    def close(self):
        for sub in self._subs:
            sub.unregister()


def wait_for_action_server(name, proc, timeout=30.0):
    """Waits until the action server ``name`` answers a client of this process (not of the skill manager's)."""
    import actionlib
    import rospy
    from actionlib.msg import TestAction

    client = actionlib.SimpleActionClient(name, TestAction)
    try:
        assert client.wait_for_server(rospy.Duration(timeout)), f"no action server {name}:\n{proc.output()[-3000:]}"
    finally:
        client.action_client.stop()


def test_an_action_skill_is_the_first_task_of_a_freshly_started_manager(wm_server, helpers, ros_node, start_node):
    server = start_node(["rosrun", "skiros2_std_skills", "count_action_server", "__name:=claims_count_server",
                         f"_action_name:={COUNT_SERVER}", "_rate:=50"], "claims_count_server")
    wait_for_action_server(COUNT_SERVER, server)
    manager = helpers.skill_manager(ros_node, wm_server.logs, "cold_robot", skills=["action_counter"],
                                    libraries=["skiros2_std_skills"])
    manager.start(["/cold_robot/get_skills", "/cold_robot/command"])
    monitor = None
    try:
        monitor = helpers.Monitor("/cold_robot")
        tid = start_task("/cold_robot", counter(5, COUNT_SERVER))  # the process's first action client
        end = monitor.wait_end(tid, 30.0)
        assert end is not None, f"task {tid} did not end:\n{manager.output()[-3000:]}"
        node = counter_node(monitor, end)
        assert end.progress[0].state == SUCCESS, (node.progress_code, node.progress_message)
        assert node.progress_message == "Counted to 5"
        assert "goal 5 succeeded" in server.output()
    finally:
        if monitor is not None:
            monitor.close()
        manager.stop()


@pytest.fixture
def concurrent_server(ros_node, start_node, helpers):
    script = os.path.join(helpers.LIB, "concurrent_count_server.py")
    proc = start_node([sys.executable, script, "__name:=claims_concurrent_server",
                       f"_action_name:={CONCURRENT_SERVER}", "_rate:=50", "_wait_for_release:=true"],
                      "claims_concurrent_server", env=helpers.child_env(ros_node))
    wait_for_action_server(CONCURRENT_SERVER, proc)
    watch = ActionWatch(CONCURRENT_SERVER, "/claims_concurrent_server")
    yield proc, watch
    watch.close()


@pytest.fixture
def action_manager(wm_server, helpers, ros_node):
    manager = helpers.skill_manager(ros_node, wm_server.logs, "action_robot", skills=["action_counter"],
                                    libraries=["skiros2_std_skills"])
    manager.start(["/action_robot/get_skills", "/action_robot/command"])
    monitor = helpers.Monitor("/action_robot")
    yield manager, monitor
    monitor.close()
    manager.stop()


def release(target):
    """Lets the concurrent server's goal ``target`` succeed (it waits at its target for this)."""
    import rospy
    from std_msgs.msg import Int32

    from skiros2_common.testing import wait_for

    pub = rospy.Publisher("/claims_concurrent_server/release", Int32, queue_size=1, latch=True)
    assert wait_for(lambda: pub.get_num_connections() > 0, 10.0), "the server did not subscribe to ~release"
    pub.publish(Int32(data=target))
    return pub


def test_stopping_one_action_task_cancels_its_own_goal_and_not_the_other(concurrent_server, action_manager):
    server, watch = concurrent_server
    manager, monitor = action_manager
    first = start_task("/action_robot", counter(3, CONCURRENT_SERVER))
    # the second task starts once the first one's goal runs, i.e. after the first one's onStart (which waits for the
    # server): a task started during it would be given the same skill instance (the start-phase bug that
    # test_claims_on_the_node.py::test_an_instance_whose_onstart_blocks_is_not_given_to_a_second_task shows)
    assert watch.wait(lambda: len(watch.feedback) == 1), (progress_of(monitor, first), server.output()[-2000:])
    second = start_task("/action_robot", counter(4, CONCURRENT_SERVER))
    # both goals are active on the server at once: each counted to its target and waits there for a release
    assert watch.wait(lambda: sorted(watch.feedback.values()) == [3, 4]), \
        (progress_of(monitor, first, second), watch.feedback, server.output()[-2000:])
    goal_of = {count: gid for gid, count in watch.feedback.items()}

    assert preempt_task("/action_robot", first) == first
    assert watch.wait(lambda: goal_of[3] in watch.results), server.output()[-2000:]
    assert watch.results[goal_of[3]].status.status == PREEMPTED
    assert watch.results[goal_of[3]].result.result == 3
    end = monitor.wait_end(first)
    assert end is not None and end.progress[0].state == FAILURE  # preempted
    assert counter_node(monitor, end).progress_message == "Stopped"

    # the other goal was not touched: still active on the server, its task still running
    assert goal_of[4] not in watch.results and monitor.ended(second) is None
    log = server.output()
    cancels = re.findall(r"goal (-?\d+) cancel requested \(id (\S+)\); active: (.*)", log)
    assert [(target, gid) for target, gid, _ in cancels] == [("3", goal_of[3])], log[-2000:]
    assert goal_of[4] in cancels[0][2]  # it was active when the cancel came
    assert f"goal 3 preempted at 3 (id {goal_of[3]})" in log

    pub = release(4)
    try:
        end = monitor.wait_end(second, 20.0)
    finally:
        pub.unregister()
    assert end is not None, monitor.by_task.get(second, [])[-1:]
    assert end.progress[0].state == SUCCESS and counter_node(monitor, end).progress_message == "Counted to 4"
    assert watch.wait(lambda: goal_of[4] in watch.results)
    assert watch.results[goal_of[4]].status.status == SUCCEEDED and watch.results[goal_of[4]].result.result == 4
    assert f"goal 4 succeeded (id {goal_of[4]})" in server.output()
    assert len(re.findall("cancel requested", server.output())) == 1
