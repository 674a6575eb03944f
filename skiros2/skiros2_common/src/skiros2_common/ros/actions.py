"""actionlib helpers.

``actionlib.SimpleActionClient.send_goal`` stores the new goal handle only after the goal is published. A server
that answers at once can deliver a transition before that: the client ignores it ("Got a transition callback on
a goal handle that we're not tracking"); when it was the result, ``done_cb`` is never called and
``wait_for_result`` never returns. :func:`send_goal` sends the goal the same way, but holds back what arrives
before the handle is stored and hands it over, in order, once it is.

``actionlib.ActionServer`` publishes its status from a timer thread that rospy does not stop before it closes
the topics: a node stopped with Ctrl-C often prints a traceback ("publish() to a closed topic").
:func:`quiet_shutdown` stops that timer when shutdown begins and drops a status message that still meets a
closed topic then.
"""

import threading

import rospy
from actionlib.simple_action_client import SimpleActionClient, SimpleGoalState


def send_goal(client, goal, done_cb=None, active_cb=None, feedback_cb=None):
    """``client.send_goal(goal, ...)`` for a SimpleActionClient, without losing early transitions or feedback.

    Other clients (anything with a ``send_goal``) are just asked to send the goal (``active_cb`` is passed only
    when given: such clients may take ``done_cb`` and ``feedback_cb`` only).
    """
    if not isinstance(client, SimpleActionClient):
        extra = {"active_cb": active_cb} if active_cb is not None else {}
        client.send_goal(goal, done_cb=done_cb, feedback_cb=feedback_cb, **extra)
        return
    lock = threading.Lock()
    early = []            # what came before the handle was stored, in order
    stored = False

    def on_transition(gh):
        with lock:
            if not stored:
                early.append((client._handle_transition, (gh,)))
                return
        client._handle_transition(gh)

    def on_feedback(gh, feedback):
        with lock:
            if not stored:
                early.append((client._handle_feedback, (gh, feedback)))
                return
        client._handle_feedback(gh, feedback)

    client.stop_tracking_goal()
    client.done_cb, client.active_cb, client.feedback_cb = done_cb, active_cb, feedback_cb
    client.simple_state = SimpleGoalState.PENDING
    gh = client.action_client.send_goal(goal, on_transition, on_feedback)
    with gh.comm_state_machine.mutex:  # the goal's callbacks run under this lock: none can interleave
        with lock:
            client.gh = gh
            stored = True
            held = list(early)
        # a transition handler reads the goal's state *now*: replaying two early transitions would hand the final
        # state over twice ("SimpleActionClient received DONE twice"); the last one is replayed, feedback all
        last = max((i for i, (handler, _) in enumerate(held) if handler == client._handle_transition), default=-1)
        for i, (handler, args) in enumerate(held):
            if handler != client._handle_transition or i == last:
                handler(*args)


def quiet_shutdown(server):
    """Stop an action server's status timer when shutdown begins (``server``: an ``actionlib.ActionServer`` or a
    ``SimpleActionServer``, started). Returns the server."""
    inner = getattr(server, "action_server", server)
    publish = inner.publish_status

    def publish_status():
        try:
            publish()
        except rospy.ROSException:
            if not rospy.core.is_shutdown_requested():
                raise

    inner.publish_status = publish_status

    def stop(_reason=""):
        timer = getattr(inner, "status_timer", None)
        if timer is not None:
            timer.shutdown()

    rospy.core.add_preshutdown_hook(stop)
    return server
