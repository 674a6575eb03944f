"""skiros2_common.ros.graph against a real roscore and a real publishing node (rostopic pub)."""

import pytest

from skiros2_common.testing import wait_for

TOPIC = "/graph_test/chatter"
PUBLISHER = "/graph_test_pub"


@pytest.fixture
def publisher(ros_node, start_node):
    import rosgraph

    proc = start_node(["rostopic", "pub", "-r", "5", TOPIC, "std_msgs/String", "data: hi",
                       f"__name:={PUBLISHER.lstrip('/')}"], name="pub")
    master = rosgraph.Master("/graph_test")
    assert wait_for(lambda: any(t == TOPIC for t, _ in master.getPublishedTopics("")), timeout=30), proc.output()
    return proc


def test_publisher_lists_a_subscriber_only_once_connected(publisher):
    import rospy
    from std_msgs.msg import String

    from skiros2_common.ros.graph import publisher_lists_subscriber, wait_for_subscription

    assert not publisher_lists_subscriber(PUBLISHER, TOPIC)
    got = []
    sub = rospy.Subscriber(TOPIC, String, got.append)
    try:
        assert wait_for_subscription(sub, PUBLISHER, 10.0)
        assert publisher_lists_subscriber(PUBLISHER, TOPIC)
        assert not publisher_lists_subscriber(PUBLISHER, "/another_topic")
        assert not publisher_lists_subscriber(PUBLISHER, TOPIC, subscriber="/someone_else")
        assert wait_for(lambda: got)                     # and messages do flow
    finally:
        sub.unregister()
    assert wait_for(lambda: not publisher_lists_subscriber(PUBLISHER, TOPIC))


def test_unknown_publisher_or_topic_without_publisher(ros_node):
    import rospy
    from std_msgs.msg import String

    from skiros2_common.ros.graph import publisher_lists_subscriber, wait_for_subscription

    assert not publisher_lists_subscriber("/no_such_node", TOPIC)
    sub = rospy.Subscriber("/graph_test/nobody", String, lambda _m: None)
    try:
        assert not wait_for_subscription(sub, "/no_such_node", 0.3)
    finally:
        sub.unregister()


def test_node_reachability_tells_a_running_a_crashed_and_an_unknown_node_apart(ros_node, start_node):
    import os
    import signal

    import rosgraph

    from skiros2_common.ros.graph import node_reachability

    name = "/graph_test_crashing"
    proc = start_node(["rostopic", "pub", "-r", "5", "/graph_test/crash", "std_msgs/String", "data: hi",
                       f"__name:={name.lstrip('/')}"], name="crashing")
    master = rosgraph.Master("/graph_test")
    assert wait_for(lambda: name in {n for _, nodes in master.getSystemState()[0] for n in nodes}, 30), proc.output()
    found = node_reachability(name)
    assert found.state == "ok" and found.uri.startswith("http://127.0.0.1:") and found.detail == ""
    assert node_reachability(name, uri=found.uri) == found  # asked at its address first
    os.killpg(proc.pid, signal.SIGKILL)                    # no chance to unregister: the master still lists it
    proc.proc.wait(10)
    gone = node_reachability(name)
    assert gone.state == "refused" and gone.uri == found.uri, gone
    assert node_reachability(name, uri=found.uri).state == "refused"
    moved = node_reachability(name, uri="http://127.0.0.1:9/")  # an old address: the master's is asked next
    assert moved.state == "refused" and moved.uri == found.uri, moved
    unknown = node_reachability("/no_such_node")
    assert unknown.state == "unregistered" and unknown.uri is None
