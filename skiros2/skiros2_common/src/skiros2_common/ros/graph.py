"""Questions about the ROS graph that rospy's own API does not answer.

rospy counts a subscriber's connection as soon as the publisher's reply header is read, a moment
before the publishing node adds the connection to its own list; a message published in that moment
is not sent to the new subscriber. Where the first messages matter (a client that starts a task and
follows its progress), wait until the publisher itself lists the connection.

Nor does rospy say whether a node is still there: the master keeps a node registered when it crashed or
when the network to its host is down, and a call to it then blocks. :func:`node_reachability` asks the
node's XML-RPC API, with a timeout, and tells the three cases apart.
"""

import collections
import errno
import http.client
import time
import xmlrpc.client

import rosgraph
import rospy

_XMLRPC_TIMEOUT = 2.0  # s: a node that does not answer its XML-RPC API within this is treated as "not yet"


class TimeoutTransport(xmlrpc.client.Transport):
    """An XML-RPC transport whose connections time out (a dead node's port may accept and never answer, a cut
    link never answers): ``xmlrpc.client.ServerProxy(uri, transport=TimeoutTransport(0.5))``."""

    def __init__(self, timeout=_XMLRPC_TIMEOUT):
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self._timeout
        return conn


Reachability = collections.namedtuple("Reachability", "state uri detail")
"""What :func:`node_reachability` found. ``state``: ``"ok"`` (the node answers), ``"unregistered"`` (the master
does not know it), ``"refused"`` (its host answers but nothing listens on the node's port: the node stopped or
crashed), ``"unreachable"`` (no answer from its host: the network to it is down, or the host is off) or
``"no_master"`` (the master does not answer and no address of the node was given); ``uri``: the node's XML-RPC
URI (None when not known); ``detail``: the error's text ("" when ok)."""

_REFUSED = {errno.ECONNREFUSED, errno.ECONNRESET}


def _xmlrpc_failure(exc, timeout):
    """``(state, text)`` for a failed XML-RPC call: ``refused`` or ``unreachable``."""
    if isinstance(exc, TimeoutError):
        return "unreachable", f"no answer within {timeout:g} s"
    if isinstance(exc, OSError):
        return ("refused" if exc.errno in _REFUSED else "unreachable"), exc.strerror or str(exc) or type(exc).__name__
    return "unreachable", f"{type(exc).__name__}: {exc}"  # something answered, but not an XML-RPC server


def _ask_node(uri, caller, timeout):
    """``(state, detail)`` of the node whose XML-RPC API is at ``uri``: ``ok``, ``refused`` or ``unreachable``."""
    try:
        xmlrpc.client.ServerProxy(uri, transport=TimeoutTransport(timeout)).getPid(caller)
    except xmlrpc.client.Error as exc:  # it answered, with an error: it is there
        return "ok", str(exc)
    except (OSError, http.client.HTTPException) as exc:
        return _xmlrpc_failure(exc, timeout)
    return "ok", ""


def node_reachability(node, timeout=_XMLRPC_TIMEOUT, uri=None):
    """Whether the ROS node ``node`` (e.g. ``/test_robot``) answers its XML-RPC API.

    Each call (the master's ``lookupNode``, the node's ``getPid``) waits at most ``timeout`` seconds, so this
    never blocks on a dead link (rosgraph's and rospy's own calls have no time limit).

    Args:
        uri: where the node was seen before: it is asked there first, and the master only when it does not
            answer there (so a node on this host stays reachable while the master's host is cut off, and a
            node that restarted is found at its new address).

    Returns:
        Reachability.
    """
    caller = rospy.get_name()
    if uri is not None:
        state, detail = _ask_node(uri, caller, timeout)
        if state == "ok":
            return Reachability("ok", uri, detail)
    master_uri = rosgraph.get_master_uri()
    try:
        code, msg, found = xmlrpc.client.ServerProxy(master_uri, transport=TimeoutTransport(timeout)).lookupNode(
            caller, node)
    except (OSError, http.client.HTTPException, xmlrpc.client.Error) as exc:
        no_master = f"the ROS master at {master_uri}: {_xmlrpc_failure(exc, timeout)[1]}"
        if uri is None:
            return Reachability("no_master", None, no_master)
        return Reachability(state, uri, f"{detail}; {no_master}")
    if code != 1:
        return Reachability("unregistered", None, msg)
    if found != uri:
        state, detail = _ask_node(found, caller, timeout)
    return Reachability(state, found, detail)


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
        code, _, info = xmlrpc.client.ServerProxy(uri, transport=TimeoutTransport()).getBusInfo(me)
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
