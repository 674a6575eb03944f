"""The skills' connections to the robot's drivers, shared in the skill manager's process: one action client per
action, one subscriber per topic (latest message), one service proxy per service, one tf buffer.

A skill that starts again finds its client connected (no wait for the server at every start), and several
skills of one robot talk to the same driver. Drivers are named by the devices' ``skiros:DriverAddress`` in the
world model (e.g. the arm's ``/mobile_panda/arm``).
"""

import threading

__all__ = ["action_client", "driver_address", "latest", "service", "tf_buffer"]

_lock = threading.Lock()
_clients = {}
_subscribers = {}
_services = {}
_tf = {}


def driver_address(element):
    """The ``skiros:DriverAddress`` of a device element.

    Raises:
        ValueError: the element has none (the robot description must give it).
    """
    if element is None or not element.hasProperty("skiros:DriverAddress", not_none=True):
        what = f"{element.id} ({element.label})" if element is not None else "the device"
        raise ValueError(f"{what} has no skiros:DriverAddress: the robot description must name its driver")
    return element.getProperty("skiros:DriverAddress").value


def _shared(registry, key, make):
    """``registry[key]``, made with ``make()`` the first time (thread-safe)."""
    with _lock:
        thing = registry.get(key)
        if thing is None:
            thing = registry[key] = make()
        return thing


def action_client(name, action_type):
    """The process's ``actionlib.SimpleActionClient`` of the action ``name``."""
    import actionlib

    return _shared(_clients, name, lambda: actionlib.SimpleActionClient(name, action_type))


class _Latest:
    def __init__(self, topic, msg_type):
        import rospy

        self.msg = None
        self.count = 0
        self.sub = rospy.Subscriber(topic, msg_type, self._on_msg, queue_size=1)

    def _on_msg(self, msg):
        self.msg = msg
        self.count += 1


def latest(topic, msg_type):
    """An object whose ``msg`` is the latest message on ``topic`` (None until one arrived)."""
    return _shared(_subscribers, topic, lambda: _Latest(topic, msg_type))


def service(name, srv_type):
    """The process's ``rospy.ServiceProxy`` of ``name`` (it connects at each call: a restarted node is found)."""
    import rospy

    return _shared(_services, name, lambda: rospy.ServiceProxy(name, srv_type))


def tf_buffer():
    """The process's tf2 buffer (with its listener, made at the first call)."""
    import tf2_ros

    def make():
        buffer = tf2_ros.Buffer()
        return buffer, tf2_ros.TransformListener(buffer)

    return _shared(_tf, "tf", make)[0]
