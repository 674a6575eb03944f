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
