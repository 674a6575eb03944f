#!/usr/bin/env python3
"""An actionlib server of ``actionlib/Test`` that runs CONCURRENT goals, each counting on its own thread.

Unlike ``count_action_server`` (a SimpleActionServer: a new goal preempts the running one), every goal is
accepted and runs next to the others (``actionlib.ActionServer``), so that a test can see which goals a client's
cancel reached:

- goal N >= 0: feedback 1, 2, ..., N at ``~rate`` Hz (default 20); then, with ``~wait_for_release`` true, the goal
  waits at N until an ``std_msgs/Int32`` N arrives on ``~release`` (the test decides when it ends); then it
  succeeds with result N;
- goal N < 0: aborted at once;
- a cancel of a goal preempts that goal only (result: the count reached); the others go on.

Every event is logged on stdout with the goal's id: ``goal N received (id G)``, ``goal N waiting for release (id
G)``, ``goal N cancel requested (id G); active: G1, G2``, ``goal N preempted at K (id G)``, ``goal N succeeded (id
G)``, ``goal N aborted (id G)``.

    python3 concurrent_count_server.py _action_name:=/concurrent_count _rate:=20 _wait_for_release:=true
"""

import threading

import actionlib
import rospy
from actionlib.msg import TestAction, TestFeedback, TestResult
from std_msgs.msg import Int32


class _Goal:
    """One accepted goal: its handle, target, and the events that end its wait."""

    def __init__(self, handle):
        self.handle = handle
        self.id = handle.get_goal_id().id
        self.target = handle.get_goal().goal
        self.cancelled = threading.Event()
        self.released = threading.Event()
        self.wake = threading.Event()  # set by a cancel or a release


class ConcurrentCountServer:
    """Counts every goal on its own thread (see the module docstring)."""

    def __init__(self, name, rate, wait_for_release):
        self._rate = rate
        self._wait_for_release = wait_for_release
        self._goals = {}
        self._lock = threading.Lock()
        self._server = actionlib.ActionServer(name, TestAction, goal_cb=self._on_goal, cancel_cb=self._on_cancel,
                                              auto_start=False)
        self._release_sub = rospy.Subscriber("~release", Int32, self._on_release)
        self._server.start()
        rospy.loginfo(f"concurrent_count_server: serving {rospy.resolve_name(name)} at {rate} Hz"
                      f"{', goals wait for ~release' if wait_for_release else ''}")

    def _on_goal(self, handle):
        goal = _Goal(handle)
        handle.set_accepted()
        with self._lock:
            self._goals[goal.id] = goal
        rospy.loginfo(f"goal {goal.target} received (id {goal.id})")
        threading.Thread(target=self._run, args=(goal,), name=f"goal-{goal.id}", daemon=True).start()

    def _on_cancel(self, handle):
        gid = handle.get_goal_id().id
        with self._lock:
            goal = self._goals.get(gid)
            active = ", ".join(sorted(self._goals))
        if goal is None:
            rospy.loginfo(f"cancel of an unknown or ended goal (id {gid}); active: {active}")
            return
        rospy.loginfo(f"goal {goal.target} cancel requested (id {gid}); active: {active}")
        goal.cancelled.set()
        goal.wake.set()

    def _on_release(self, msg):
        with self._lock:
            goals = [g for g in self._goals.values() if g.target == msg.data]
        for goal in goals:
            goal.released.set()
            goal.wake.set()

    def _end(self, goal, how, count, text):
        with self._lock:
            self._goals.pop(goal.id, None)
        rospy.loginfo(f"goal {goal.target} {text} (id {goal.id})")  # before the result: who gets it sees the line
        getattr(goal.handle, how)(TestResult(result=count), text)

    def _run(self, goal):
        if goal.target < 0:
            self._end(goal, "set_aborted", goal.target, "aborted")
            return
        count = 0
        period = 1.0 / self._rate
        while count < goal.target:
            if goal.cancelled.wait(period):
                self._end(goal, "set_canceled", count, f"preempted at {count}")
                return
            count += 1
            goal.handle.publish_feedback(TestFeedback(feedback=count))
        if self._wait_for_release:
            rospy.loginfo(f"goal {goal.target} waiting for release (id {goal.id})")
            while not goal.wake.wait(1.0):
                if rospy.is_shutdown():
                    return
            if goal.cancelled.is_set():
                self._end(goal, "set_canceled", count, f"preempted at {count}")
                return
        self._end(goal, "set_succeeded", count, "succeeded")


def main():
    rospy.init_node("concurrent_count_server")
    ConcurrentCountServer(rospy.get_param("~action_name", "concurrent_count"), float(rospy.get_param("~rate", 20.0)),
                          bool(rospy.get_param("~wait_for_release", False)))
    rospy.spin()


if __name__ == "__main__":
    from skiros2_common.tools.node_help import exit_if_help

    exit_if_help("concurrent_count_server.py [_action_name:=concurrent_count] [_rate:=20] "
                 "[_wait_for_release:=false]", __doc__)
    main()
