"""Questions about the ROS graph that rospy's own API does not answer.

rospy counts a subscriber's connection as soon as the publisher's reply header is read, a moment
before the publishing node adds the connection to its own list; a message published in that moment
is not sent to the new subscriber. Where the first messages matter (a client that starts a task and
follows its progress), wait until the publisher itself lists the connection.
"""

import time
import xmlrpc.client

import rosgraph
import rospy

_XMLRPC_TIMEOUT = 2.0  # s: a node that does not answer its XML-RPC API within this is treated as "not yet"


class _TimeoutTransport(xmlrpc.client.Transport):
    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = _XMLRPC_TIMEOUT
        return conn


def publisher_lists_subscriber(publisher_node, topic, subscriber=None):
    """True when ``publisher_node`` reports (getBusInfo) an outgoing connection on ``topic`` to ``subscriber``.

    Args:
        publisher_node: resolved name of the publishing node, e.g. ``/test_robot``.
        topic: resolved topic name, e.g. ``/test_robot/monitor``.
        subscriber: the subscribing node's name; default this node.
    """
    me = rospy.get_name()
    subscriber = subscriber or me
    try:
        uri = rosgraph.Master(me).lookupNode(publisher_node)
        code, _, info = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport()).getBusInfo(me)
    except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
        return False
    return code == 1 and any(c[2] == "o" and c[4] == topic and c[1] == subscriber for c in info)


def wait_for_subscription(subscriber, publisher_node, timeout):
    """Waits until ``subscriber`` (a rospy.Subscriber) is connected on both ends to ``publisher_node``.

    Returns:
        True when connected within ``timeout`` seconds, else False.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if subscriber.get_num_connections() > 0 and publisher_lists_subscriber(publisher_node, subscriber.resolved_name):
            return True
        time.sleep(0.01)
    return False
