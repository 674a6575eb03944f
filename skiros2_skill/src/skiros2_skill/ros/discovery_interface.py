"""Discovery of nodes on a namespace: who is there, who went away.

A discoverable node (the skill manager) publishes its name on ``/<ns>/description`` (``std_msgs/String``,
latched) when it starts and each time someone pings ``/<ns>/discovery`` (``std_msgs/Empty``). A discovering
client (SkillLayerInterface) pings every ``period`` seconds and calls ``on_active(name)`` for each new name,
``on_inactive(name)`` when a name has not answered for two periods.

.. code-block:: python

    class Manager(DiscoverableNode):
        def __init__(self):
            self.init_discovery("skill_managers", rospy.get_name())

    class Client(DiscoveryInterface):
        def __init__(self):
            self.init_discovery("skill_managers", self.on_active, self.on_inactive)

Timing uses the wall clock (a client works with ``use_sim_time`` and no ``/clock``).
"""

from __future__ import annotations

import queue
import threading
import time

import rospy
from std_msgs.msg import Empty, String

import skiros2_common.tools.logger as log

__all__ = ["DiscoverableNode", "DiscoveryInterface"]

_TAG = "discovery"


def _topics(ns):
    ns = "/" + ns.strip("/")
    return ns + "/discovery", ns + "/description"


class DiscoverableNode:
    """A node that answers discovery pings with its name."""

    def init_discovery(self, ns, node_id):
        """Starts answering on ``/<ns>/discovery`` with ``node_id`` on ``/<ns>/description`` (and says it once now).

        Args:
            ns: the discovery namespace, e.g. ``skill_managers``.
            node_id: the name clients use to reach the node, e.g. ``/test_robot``.
        """
        ping, description = _topics(ns)
        self._discovery_id = node_id
        self._discovery_pub = rospy.Publisher(description, String, queue_size=10, latch=True)
        self._discovery_sub = rospy.Subscriber(ping, Empty, self._on_discovery_ping, queue_size=10)
        self._discovery_pub.publish(String(data=node_id))

    def _on_discovery_ping(self, _msg):
        pub = getattr(self, "_discovery_pub", None)
        if pub is not None:
            try:
                pub.publish(String(data=self._discovery_id))
            except rospy.ROSException:  # shutting down
                pass

    def shutdown_discovery(self):
        """Stops answering (the node is going away)."""
        for name in ("_discovery_sub", "_discovery_pub"):
            handle = getattr(self, name, None)
            if handle is not None:
                handle.unregister()
                setattr(self, name, None)


class DiscoveryInterface:
    """Finds the nodes of a namespace and follows their presence."""

    def init_discovery(self, ns, on_active, on_inactive, period=1.0):
        """Starts discovering.

        Args:
            ns: the discovery namespace, e.g. ``skill_managers``.
            on_active: ``on_active(name)``, called (on a worker thread, one call at a time) for each node that
                appears, and again if it comes back after being inactive.
            on_inactive: ``on_inactive(name)``, called when a node has not answered for two periods.
            period: seconds between pings.
        """
        ping, description = _topics(ns)
        self._discovery_period = float(period)
        self._discovery_on_active = on_active
        self._discovery_on_inactive = on_inactive
        self._discovery_seen = {}  # name -> wall time of its last answer
        self._discovery_active = set()
        self._discovery_lock = threading.Lock()
        self._discovery_events = queue.Queue()
        self._discovery_stop = threading.Event()
        self._discovery_ping_pub = rospy.Publisher(ping, Empty, queue_size=10)
        self._discovery_sub = rospy.Subscriber(description, String, self._on_discovery_description, queue_size=50)
        self._discovery_worker = threading.Thread(target=self._discovery_work, name="discovery-callbacks",
                                                  daemon=True)
        self._discovery_worker.start()
        self._discovery_thread = threading.Thread(target=self._discovery_loop, name="discovery-ping", daemon=True)
        self._discovery_thread.start()

    @property
    def discovered(self):
        """The names that are active now."""
        with self._discovery_lock:
            return set(self._discovery_active)

    def ping(self):
        """Asks every node to say its name now."""
        try:
            self._discovery_ping_pub.publish(Empty())
        except rospy.ROSException:
            pass

    def _on_discovery_description(self, msg):
        name = msg.data
        if not name:
            return
        with self._discovery_lock:
            self._discovery_seen[name] = time.monotonic()
            if name in self._discovery_active:
                return
            self._discovery_active.add(name)
        self._discovery_events.put(("active", name))

    def _discovery_loop(self):
        while not self._discovery_stop.is_set() and not rospy.is_shutdown():
            self.ping()
            if self._discovery_stop.wait(self._discovery_period):
                break
            now = time.monotonic()
            gone = []
            with self._discovery_lock:
                for name in list(self._discovery_active):
                    if now - self._discovery_seen.get(name, 0.0) > 2.0 * self._discovery_period:
                        self._discovery_active.discard(name)
                        gone.append(name)
            for name in gone:
                self._discovery_events.put(("inactive", name))

    def _discovery_work(self):
        while True:
            event = self._discovery_events.get()
            if event is None:
                return
            kind, name = event
            callback = self._discovery_on_active if kind == "active" else self._discovery_on_inactive
            if callback is None:
                continue
            try:
                callback(name)
            except Exception as exc:  # a client callback must not stop discovery
                log.error(_TAG, f"{kind} callback for {name} raised {type(exc).__name__}: {exc}")

    def shutdown_discovery(self):
        """Stops pinging and calling back."""
        stop = getattr(self, "_discovery_stop", None)
        if stop is None or stop.is_set():
            return
        stop.set()
        self._discovery_events.put(None)
        self._discovery_sub.unregister()
        self._discovery_ping_pub.unregister()
