"""skiros2_common.ros.actions.send_goal against a real action server that answers at once (a negative count aborts).

The race is made certain, not left to chance: the action client's own ``send_goal`` returns only after the
server's answer has been received (as when the sending thread is descheduled right after publishing the goal).
Plain ``SimpleActionClient.send_goal`` then loses the result; ``send_goal`` does not.
"""

import pytest

from skiros2_common.testing import wait_for


@pytest.fixture
def slow_returning_client(count_server):
    """A SimpleActionClient whose goal publication returns only once the server's answer is in."""
    import actionlib
    import actionlib.msg as action_msgs
    import rospy
    from actionlib.action_client import CommState

    server = count_server()
    client = actionlib.SimpleActionClient(server.name, action_msgs.TestAction)
    assert client.wait_for_server(rospy.Duration(30.0))
    inner_send = client.action_client.send_goal

    def send_then_wait_for_the_answer(goal, transition_cb=None, feedback_cb=None):
        gh = inner_send(goal, transition_cb, feedback_cb)
        assert wait_for(lambda: gh.get_comm_state() == CommState.DONE, timeout=10.0), "the server did not answer"
        return gh

    client.action_client.send_goal = send_then_wait_for_the_answer
    yield client
    client.action_client.stop()


def test_plain_send_goal_loses_an_immediate_result(slow_returning_client):
    import actionlib.msg as action_msgs
    import rospy

    called = []
    slow_returning_client.send_goal(action_msgs.TestGoal(goal=-1), done_cb=lambda *a: called.append(a))
    assert not slow_returning_client.wait_for_result(rospy.Duration(1.0))   # actionlib's bug, reproduced
    assert called == []


def test_send_goal_delivers_an_immediate_result(slow_returning_client):
    import actionlib.msg as action_msgs
    import rospy
    from actionlib_msgs.msg import GoalStatus

    from skiros2_common.ros.actions import send_goal

    called = []
    send_goal(slow_returning_client, action_msgs.TestGoal(goal=-1), done_cb=lambda *a: called.append(a))
    assert slow_returning_client.wait_for_result(rospy.Duration(10.0))
    assert slow_returning_client.get_state() == GoalStatus.ABORTED
    assert [(status, result.result) for status, result in called] == [(GoalStatus.ABORTED, -1)]


def test_send_goal_on_a_normal_goal_calls_done_once(count_server):
    import actionlib
    import actionlib.msg as action_msgs
    import rospy
    from actionlib_msgs.msg import GoalStatus

    from skiros2_common.ros.actions import send_goal

    server = count_server()
    client = actionlib.SimpleActionClient(server.name, action_msgs.TestAction)
    try:
        assert client.wait_for_server(rospy.Duration(30.0))
        called = []
        send_goal(client, action_msgs.TestGoal(goal=2), done_cb=lambda *a: called.append(a))
        assert client.wait_for_result(rospy.Duration(10.0))
        assert [(status, result.result) for status, result in called] == [(GoalStatus.SUCCEEDED, 2)]
    finally:
        client.action_client.stop()
