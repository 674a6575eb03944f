"""actionlib helpers.

``actionlib.SimpleActionClient.send_goal`` stores the new goal handle only after the goal is published. A server
that answers at once (a goal refused or failed in a few milliseconds) can deliver the result before that: the
client then ignores the transition ("Got a transition callback on a goal handle that we're not tracking"), the
``done_cb`` is never called and ``wait_for_result`` never returns. :func:`send_goal` closes that gap.
"""

from actionlib.action_client import CommState
from actionlib.simple_action_client import SimpleGoalState


def send_goal(client, goal, done_cb=None, active_cb=None, feedback_cb=None):
    """``client.send_goal(goal, ...)`` on a SimpleActionClient, replaying a transition it ignored meanwhile.

    Clients that are not SimpleActionClients (no goal handle to look at) are just asked to send the goal
    (``active_cb`` is passed only when given: such clients may take ``done_cb`` and ``feedback_cb`` only).
    """
    extra = {"active_cb": active_cb} if active_cb is not None else {}
    client.send_goal(goal, done_cb=done_cb, feedback_cb=feedback_cb, **extra)
    gh = getattr(client, "gh", None)
    machine = getattr(gh, "comm_state_machine", None)
    if machine is None:
        return
    with machine.mutex:  # the client's callbacks run under this lock: no transition can interleave
        if machine.state == CommState.DONE and client.simple_state != SimpleGoalState.DONE:
            client._handle_transition(gh)
