"""Client of the world model scene: elements, relations, templates, grounding, and an optional local cache.

Skill libraries use it as the original SkiROS2's::

    import skiros2_world_model.ros.world_model_interface as wmi
    wm = wmi.WorldModelInterface("my_node", make_cache=True)
    cup = wm.resolve_element(wmi.Element("skiros:Product", "cup"))

Every call goes to the world model server (node ``wm``) through relative service names
(``wm/get``, ``wm/modify``, ``wm/scene/set_relation``, ``wm/scene/query_relations``) on persistent
proxies that reconnect when the server restarts (see :mod:`.ontology_interface`). Failures raise
:class:`WmException`, carrying the server's message when the server answered.

The cache (``make_cache=True``): ``get_element`` answers from a process-wide copy of the scene kept
coherent from ``wm/monitor``. Elements enter the cache from monitor messages (add, update) and from
answers of the server (get, resolve, get_scene, get_branch) taken while the cache is in step with the
server (the answer's ``snapshot_id`` is the last one the cache has seen). The cache is cleared when
the snapshot chain has a gap (``prev_snapshot_id`` is not the last id seen), on ``reset`` and when the
connection to the server is re-established; removed elements are dropped and both ends of a changed
relation are dropped when their cached copy does not show the change. An element this process
changed is answered from the server until the cache has caught up with that change, so a client
always reads its own writes. A cache hit costs a few microseconds (a copy of the cached element:
callers may modify what they get).
"""

import threading
import weakref

import rospy

import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core.world_element import Element
from skiros2_world_model.core.scene_cache import MonitorHub, SceneCache, clone_element
from skiros2_world_model.core.world_model_abstract_interface import WmException
from skiros2_world_model.core.world_model_client import WorldModelClient
from skiros2_world_model.ros.ontology_interface import OntologyInterface, register_own_file, wait_for_services

__all__ = ["Element", "SceneCache", "WmException", "WorldModelInterface", "clone_element"]

register_own_file(__file__)


class _MonitorHub(MonitorHub):
    """The one ``wm/monitor`` subscription of the process (a process-wide hub)."""

    _instance = None
    _instance_lock = threading.Lock()

    def __init__(self):
        super().__init__()
        self._subscriber = None

    @classmethod
    def get(cls):
        with cls._instance_lock:
            if cls._instance is None:
                cls._instance = cls()
            return cls._instance

    def subscribe(self):
        with self._lock:
            if self._subscriber is None:
                self._subscriber = rospy.Subscriber("wm/monitor", msgs.WmMonitor, self.on_message, tcp_nodelay=True)

    def enable_cache(self):
        self.cache_enabled = True
        self.subscribe()


class WorldModelInterface(WorldModelClient, OntologyInterface):
    """Client of the world model scene (and, as an OntologyInterface, of its ontology), over ROS.

    The methods are those of :class:`~skiros2_world_model.core.world_model_client.WorldModelClient`; this class
    adds the ROS transport (persistent proxies that reconnect) and the monitor-coherent cache.

    Args:
        author_name: named as the author of every change (followed by the caller's file and line).
        make_cache: answer ``get_element`` from a local copy kept coherent from ``wm/monitor``
            (needs ``rospy.init_node``; shared by every cached interface of the process).
        allow_spinning: kept for the signature of the original (ROS 2 line); rospy needs no spinning.
        wait_timeout: seconds to wait for the world model services (default
            :data:`~skiros2_world_model.ros.ontology_interface.DEFAULT_WAIT_TIMEOUT`).

    Raises:
        WmException: the world model server is not running (the message says what to start).
    """

    def __init__(self, author_name="test", make_cache=False, allow_spinning=True, wait_timeout=None):
        OntologyInterface.__init__(self, author_name, wait_timeout)
        self._allow_spinning = allow_spinning
        self._get_srv = self._service("wm/get", srvs.WmGet)
        self._modify_srv = self._service("wm/modify", srvs.WmModify)
        self._set_relation_srv = self._service("wm/scene/set_relation", srvs.WmSetRelation)
        self._query_relations_srv = self._service("wm/scene/query_relations", srvs.WmQueryRelations)
        wait_for_services(["wm/get", "wm/modify"], self._wait_timeout)
        self._hub = _MonitorHub.get()
        self._token = object()
        weakref.finalize(self, self._hub.set_callback, self._token, None)
        self._make_cache = bool(make_cache)
        if self._make_cache and not rospy.core.is_initialized():
            log.warn("WorldModelInterface", "make_cache needs rospy.init_node() first (to follow wm/monitor): "
                     "working without the cache")
            self._make_cache = False
        self._cache = None
        if self._make_cache:
            self._hub.enable_cache()
            self._cache = self._hub.cache

    def _on_reconnect(self):
        if self._hub.cache_enabled:
            self._hub.cache.clear(forget_snapshot=True)

    @property
    def _shared_cache(self):
        return self._hub.active_cache

    @property
    def cache(self):
        """The process-wide SceneCache (None when this interface was made without cache)."""
        return self._cache

    def set_monitor_cb(self, cb):
        """Calls ``cb(WmMonitor message)`` for every change of the scene (after the cache took it); None stops."""
        if cb is not None:
            self._hub.subscribe()
        self._hub.set_callback(self._token, cb)

    def get_scene_name(self):
        """The scene file the world model server was started with (parameter ``wm/init_scene``), or ""."""
        return rospy.get_param("wm/init_scene", "")
