"""Client of the world model's ontology services: SPARQL queries, ontology edits, load/save, the lock.

``OntologyInterface`` talks to the world model server through *relative* service names
(``wm/ontology/query``, ``wm/ontology/modify``, ``wm/load_and_save``, ``wm/lock``), so a node
pushed into a namespace finds the world model of that namespace.

Calls go through persistent service proxies (about 0.1-0.2 ms a call instead of 1.2-1.7 ms for a
new connection each time). When the server restarts, the broken connection is detected on the
next call, the proxy is recreated and the call retried once, after waiting (with a timeout) for
the service to come back. Every failure raises :class:`WmException`: a missing service says which
one and what to start; a request the server rejected carries the server's message.
"""

import ast
import os
import re
import socket
import threading
import time

import genpy
import rosgraph
import rospy
from std_srvs.srv import SetBool

import skiros2_msgs.srv as srvs
from skiros2_world_model.core.ontology_client import OntologyClient, caller_tag, register_own_file
from skiros2_world_model.core.world_model_abstract_interface import WmException

__all__ = ["DEFAULT_WAIT_TIMEOUT", "OntologyInterface", "WmException", "caller_tag", "register_own_file"]

register_own_file(__file__)

DEFAULT_WAIT_TIMEOUT = float(os.environ.get("SKIROS2_WM_TIMEOUT", "5.0"))
"""Seconds a client waits for a world model service (at construction, and after a lost connection).
Set the environment variable ``SKIROS2_WM_TIMEOUT`` or pass ``wait_timeout`` to change it."""

START_HINT = ("Start the world model server: `rosrun skiros2_world_model world_model_server_node` "
              "or `roslaunch skiros2 world_model_server.launch`.")

_SERVER_ERROR = re.compile(r"responded with an error: (.*)\Z", re.S)
_SERVER_PREFIXES = ("error processing request: ", "service cannot process request: ")


def server_message(exc_text):
    """The server's own text in a rospy ServiceException message, or None if the server did not answer."""
    match = _SERVER_ERROR.search(exc_text)
    if match is None:
        return None
    text = match.group(1).strip()
    if text[:2] in ("b'", 'b"'):
        try:
            text = ast.literal_eval(text).decode("utf-8", "replace")
        except (ValueError, SyntaxError):
            pass
    for prefix in _SERVER_PREFIXES:
        if text.startswith(prefix):
            text = text[len(prefix):]
    return text


def master_online():
    """True if the ROS master of this process answers."""
    try:
        return rosgraph.Master("/skiros2_wm_client").is_online()
    except Exception:  # noqa: BLE001 - any failure means: not reachable
        return False


def missing_service_message(resolved_name, waited):
    """The text of the WmException for a service that is not there."""
    if not master_online():
        return (f"No ROS master at {rosgraph.get_master_uri()}, so no world model service {resolved_name}: "
                f"start `roscore` (or `roslaunch skiros2 skiros.launch`). {START_HINT}")
    return f"World model service {resolved_name} is not available (waited {waited:.1f} s). {START_HINT}"


def wait_for_services(names, timeout):
    """Waits until every service of ``names`` answers, ``timeout`` seconds in all.

    Raises:
        WmException: a service did not appear in time (says which one and what to start).
    """
    deadline = time.monotonic() + timeout
    for name in names:
        resolved = rospy.names.resolve_name(name)
        remaining = max(deadline - time.monotonic(), 0.05)
        try:
            rospy.wait_for_service(resolved, remaining)
        except rospy.ROSInterruptException:
            raise
        except rospy.ROSException:
            raise WmException(missing_service_message(resolved, timeout), service=resolved) from None


DEAD_PEER_TIMEOUT = float(os.environ.get("SKIROS2_WM_DEAD_PEER_TIMEOUT", "10.0"))
"""Seconds after which a persistent connection to a server that stopped answering on the network (a cut link, a
powered-off machine) is given up, instead of TCP's ~15 minutes: the call then fails (and reconnects). A server
that is alive but slow is not affected (its machine acknowledges the packets)."""


def _bound_dead_peer_wait(proxy):
    """Keepalive probes every 2 s and ``TCP_USER_TIMEOUT`` on a persistent proxy's connection (once)."""
    transport = getattr(proxy, "transport", None)
    sock = getattr(transport, "socket", None)
    if sock is None or getattr(transport, "_skiros2_bounded", False):
        return
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_KEEPALIVE, 1)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_KEEPIDLE, 2)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_KEEPINTVL, 2)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_KEEPCNT, 3)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_USER_TIMEOUT, int(DEAD_PEER_TIMEOUT * 1000))
    except (OSError, AttributeError):  # not Linux, or a socket that is already gone: rospy's defaults stay
        return
    transport._skiros2_bounded = True


class _ConnectionLost(Exception):
    """The server did not answer (no connection, broken connection): worth one reconnection."""


class ServiceClient:
    """A service of the world model behind a persistent proxy that reconnects once when the server restarts.

    Args:
        name: service name (relative names resolve in the node's namespace).
        srv_class: the service type.
        timeout: seconds to wait for the service when reconnecting (a callable is read at each use).
        persistent: keep one connection (calls are serialized by a lock); False opens one per call and
            lets calls run in parallel (needed for ``wm/lock``, whose calls block on the server).
        on_reconnect: called (no arguments) when a lost connection is being re-established.
    """

    def __init__(self, name, srv_class, timeout=DEFAULT_WAIT_TIMEOUT, persistent=True, on_reconnect=None):
        self.name = name
        self.resolved_name = rospy.names.resolve_name(name)
        self._class = srv_class
        self._timeout = timeout
        self._persistent = persistent
        self._on_reconnect = on_reconnect
        self._proxy = None
        self._lock = threading.Lock()
        self.reconnections = 0

    @property
    def timeout(self):
        return self._timeout() if callable(self._timeout) else self._timeout

    def wait(self, timeout=None):
        """Waits for the service.

        Raises:
            WmException: not there within the timeout.
        """
        wait_for_services([self.resolved_name], self.timeout if timeout is None else timeout)

    def available(self, timeout=0.5):
        try:
            rospy.wait_for_service(self.resolved_name, timeout)
            return True
        except rospy.ROSInterruptException:
            raise
        except rospy.ROSException:
            return False

    def close(self):
        with self._lock:
            self._drop()

    def _drop(self):
        if self._proxy is not None:
            try:
                self._proxy.close()
            except Exception:  # noqa: BLE001,S110 - a broken transport may fail to close; it is dropped anyway
                pass
            self._proxy = None

    def __call__(self, request):
        """Calls the service with a request message and returns the response.

        Raises:
            WmException: the server rejected the request (its message is carried), or the service is
                not reachable even after waiting for it and reconnecting.
        """
        if not self._persistent:
            return self._call(request, rospy.ServiceProxy(self.resolved_name, self._class), retry=True)
        with self._lock:
            return self._call(request, None, retry=True)

    def _call(self, request, proxy, retry):
        try:
            return self._call_once(request, proxy)
        except _ConnectionLost as lost:
            if not retry:
                raise WmException(f"{self.resolved_name}: the connection to the world model failed ({lost}). "
                                  f"{START_HINT}", service=self.resolved_name) from None
        self.reconnections += 1
        if self._on_reconnect is not None:
            self._on_reconnect()
        self.wait()
        return self._call(request, None if self._persistent else rospy.ServiceProxy(self.resolved_name, self._class),
                          retry=False)

    def _call_once(self, request, proxy):
        if proxy is None:
            if self._proxy is None:
                self._proxy = rospy.ServiceProxy(self.resolved_name, self._class, persistent=True)
            proxy = self._proxy
        try:
            response = proxy.call(request)
            if self._persistent:
                _bound_dead_peer_wait(proxy)
            return response
        except rospy.ServiceException as e:
            text = server_message(str(e))
            if text is None:
                self._drop()
                raise _ConnectionLost(str(e)) from None
            raise WmException(f"{self.resolved_name}: {text}", service=self.resolved_name, server_message=text) from None
        except rospy.ROSInterruptException:
            raise
        except (rospy.exceptions.TransportException, OSError) as e:
            self._drop()
            raise _ConnectionLost(f"{e.__class__.__name__}: {e}") from None
        except (rospy.ROSSerializationException, genpy.SerializationError, TypeError, ValueError, AttributeError) as e:
            # the request itself is malformed; the connection's write buffer may hold part of it
            self._drop()
            raise WmException(f"{self.resolved_name}: the request could not be serialized: {e}",
                              service=self.resolved_name) from None


class OntologyInterface(OntologyClient):
    """Client of the world model's ontology over ROS (see :class:`~skiros2_world_model.core.ontology_client.
    OntologyClient` for the methods).

    Args:
        author_name: named as the author of every change this client makes (followed by the file and line
            of the caller).
        wait_timeout: seconds to wait for the world model services (default :data:`DEFAULT_WAIT_TIMEOUT`).

    Raises:
        WmException: the world model server is not running (the message says what to start).
    """

    def __init__(self, author_name="test", wait_timeout=None):
        OntologyClient.__init__(self, author_name)
        self._wait_timeout = DEFAULT_WAIT_TIMEOUT if wait_timeout is None else float(wait_timeout)
        self._ontology_query = self._service("wm/ontology/query", srvs.WoQuery)
        self._ontology_modify = self._service("wm/ontology/modify", srvs.WoModify)
        self._load_and_save = self._service("wm/load_and_save", srvs.WoLoadAndSave)
        self._lock_srv = self._service("wm/lock", SetBool, persistent=False)
        wait_for_services(["wm/ontology/modify"], self._wait_timeout)

    # --- plumbing -------------------------------------------------------------------------------
    def _service(self, name, srv_class, persistent=True):
        return ServiceClient(name, srv_class, lambda: self._wait_timeout, persistent, self._on_reconnect)

    def _on_reconnect(self):
        """Hook: a lost connection to the server is being re-established (the server may have restarted)."""

    @property
    def wait_timeout(self):
        """Seconds to wait for a service that is not there (settable)."""
        return self._wait_timeout

    @wait_timeout.setter
    def wait_timeout(self, seconds):
        self._wait_timeout = float(seconds)

    def is_connected(self, timeout=2.0):
        """True if the world model server answers within ``timeout`` seconds (returns at once when it is up)."""
        return self._ontology_modify.available(timeout)
