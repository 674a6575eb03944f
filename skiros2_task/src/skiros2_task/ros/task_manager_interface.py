"""Client of the task manager: ``TaskManagerInterface`` sends goals to the ``/tm/task_plan`` action.

.. code-block:: python

    tm = TaskManagerInterface()
    if tm.plan("(skiros:contain skiros:LargeBox-80 skiros:Product-3)"):
        result = tm.wait_for_result()   # AssignTaskResult: progress_code 1 (failed), 2 (nothing to do), 3 (task JSON)
"""

from __future__ import annotations

__all__ = ["TaskManagerInterface"]

DEFAULT_ACTION = "/tm/task_plan"


class TaskManagerInterface:
    """The original's API on an ``actionlib.SimpleActionClient`` of ``skiros2_msgs/AssignTaskAction``.

    Args:
        action: the action name (default ``/tm/task_plan``).
        author: the goal's ``author``.
        wait: seconds the constructor waits for the server (as the original, which waits; 0: no wait).
    """

    def __init__(self, action=DEFAULT_ACTION, author="task_manager_interface", wait=5.0):
        import actionlib
        import rospy

        import skiros2_msgs.msg as msgs

        self._msgs = msgs
        self._author = author
        self._client = actionlib.SimpleActionClient(action, msgs.AssignTaskAction)
        if wait:
            self._client.wait_for_server(rospy.Duration(wait))

    def is_available(self):
        """True when the task manager's action server is connected."""
        import rospy

        return self._client.wait_for_server(rospy.Duration(0.01))

    def plan(self, goals, done_cb=None, feedback_cb=None, wait=0.1):
        """Sends ``goals`` (a PDDL goal text) to the task manager.

        ``done_cb(status, result)`` is called when the result arrives, ``feedback_cb(feedback)`` on feedback.
        Returns False when the server does not answer within ``wait`` seconds (nothing is sent then).
        """
        import rospy

        if not self._client.wait_for_server(rospy.Duration(wait)):
            return False
        from skiros2_common.ros.actions import send_goal

        send_goal(self._client, self._msgs.AssignTaskGoal(author=self._author, goals=goals), done_cb=done_cb,
                  feedback_cb=feedback_cb)
        return True

    def preempt(self):
        """Cancels every goal of the task manager (the planning stops)."""
        self._client.cancel_all_goals()

    def wait_for_result(self, timeout=None):
        """Waits for the result of the last goal (``timeout`` seconds, None: forever); returns it (None if none)."""
        import rospy

        self._client.wait_for_result(rospy.Duration(timeout) if timeout else rospy.Duration())
        return self._client.get_result()

    def get_result(self):
        """The result of the last goal (``AssignTaskResult``), or None while there is none."""
        return self._client.get_result()

    def get_state(self):
        """The actionlib ``GoalStatus`` of the last goal."""
        return self._client.get_state()
