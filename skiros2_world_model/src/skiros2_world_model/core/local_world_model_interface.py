"""The world model interface in-process: the original's ``WorldModelInterface`` API answered by a
:class:`~skiros2_world_model.core.world_model_service.WorldModelService` in the same process, with no ROS master.

Skills and skill libraries can be tested without ROS with it (the skill engine's and the task planner's unit tests
do), and it is a real world model: the service is the one the ROS node serves, and the client logic is the
ROS client's (:class:`~skiros2_world_model.core.world_model_client.WorldModelClient`); only the transport
differs (a function call instead of a ROS service). So the two cannot drift: the contract tests in
``skiros2_world_model/test/contract`` run the same suite against both.

    from skiros2_world_model.core.local_world_model_interface import LocalWorldModelInterface
    wmi = LocalWorldModelInterface("my_test")
    cup = wmi.add_element(wmi.Element("skiros:Product", "cup"))
"""

from __future__ import annotations

import os
import threading

from std_srvs.srv import SetBoolResponse

from .errors import WorldModelError
from .ontology_client import register_own_file
from .scene_cache import MonitorHub
from .world_model_abstract_interface import WmException
from .world_model_client import WorldModelClient
from .world_model_service import WorldModelConfig, WorldModelService

__all__ = ["LocalWorldModelInterface", "base_ontology_dir", "local_service"]

register_own_file(__file__)


def base_ontology_dir() -> str:
    """The folder of the base ontologies (``skiros2/owl``): from ROS_PACKAGE_PATH when set up, else next to this
    source tree."""
    try:
        import rospkg

        return os.path.join(rospkg.RosPack().get_path("skiros2"), "owl")
    except Exception:  # noqa: BLE001 - no ROS package path: the source tree's copy
        here = os.path.dirname(os.path.abspath(__file__))
        return os.path.normpath(os.path.join(here, "..", "..", "..", "..", "skiros2", "skiros2", "owl"))


def local_service(workspace_dir: str = "", init_scene: str = "", reasoners_pkgs=(), **config) -> WorldModelService:
    """A started world model service without a journal (unless ``use_journal=True`` and a ``journal_dir``
    are given), on the base ontologies and those of ``workspace_dir``."""
    config.setdefault("use_journal", False)
    base = base_ontology_dir()
    service = WorldModelService(WorldModelConfig(workspace_dir=workspace_dir or base, base_dir=base,
                                                 init_scene=init_scene, reasoners_pkgs=list(reasoners_pkgs),
                                                 **config))
    service.start()
    return service


class _Call:
    """A transport callable: the service handler, its refusals raised as the ROS client raises them."""

    def __init__(self, name, handler):
        self.name = name
        self._handler = handler

    def __call__(self, request):
        try:
            return self._handler(request)
        except WorldModelError as e:
            raise WmException(f"{self.name}: {e}", service=self.name, server_message=str(e)) from None


class _LocalHub(MonitorHub):
    """The monitor messages of one service, taken from its publish hook."""

    def __init__(self, service):
        super().__init__()
        self.cache.last_snapshot_id = service.snapshot_id
        service.add_monitor_listener(self.on_message)


class LocalWorldModelInterface(WorldModelClient):
    """The world model interface of the original, answered in-process (see the module doc).

    Args:
        author_name: named as the author of every change.
        service: the world model to talk to (several interfaces may share one, as several clients share a
            server); default a new one (:func:`local_service`: the base ontologies, an empty scene, no journal).
        make_cache: answer ``get_element`` from a cache kept coherent from the service's monitor messages, as the
            ROS interface does.
        caller: the node name the advisory lock is taken for.
    """

    _hubs: dict = {}
    _hubs_lock = threading.Lock()

    def __init__(self, author_name="test", service: WorldModelService | None = None, make_cache=False,
                 caller="/local"):
        WorldModelClient.__init__(self, author_name)
        self.service = service if service is not None else local_service()
        self._caller = caller
        self._sub_classes_cache, self._sub_properties_cache = {}, {}  # per world model, not per process
        self._hierarchy_lock = threading.Lock()
        s = self.service
        self._get_srv = _Call("wm/get", s.get)
        self._modify_srv = _Call("wm/modify", s.modify)
        self._set_relation_srv = _Call("wm/scene/set_relation", s.set_relation)
        self._query_relations_srv = _Call("wm/scene/query_relations", s.query_relations)
        self._ontology_query = _Call("wm/ontology/query", s.ontology_query)
        self._ontology_modify = _Call("wm/ontology/modify", s.ontology_modify)
        self._load_and_save = _Call("wm/load_and_save", s.load_and_save)
        self._lock_srv = _Call("wm/lock", self._lock)
        with self._hubs_lock:
            hub = self._hubs.get(id(s))
            if hub is None:
                hub = self._hubs[id(s)] = _LocalHub(s)
        self._hub = hub
        self._token = object()
        if make_cache:
            hub.cache_enabled = True
        self._cache = hub.cache if make_cache else None

    def _lock(self, req):
        ok, why = self.service.lock_request(self._caller, bool(req.data))
        return SetBoolResponse(success=ok, message=why)

    @property
    def _shared_cache(self):
        return self._hub.active_cache

    @property
    def cache(self):
        """The SceneCache of this world model (None when this interface was made without cache)."""
        return self._cache

    def set_monitor_cb(self, cb):
        """Calls ``cb(WmMonitor message)`` for every change of the scene; None stops."""
        self._hub.set_callback(self._token, cb)

    def get_scene_name(self):
        return self.service.init_scene

    def is_connected(self, timeout=2.0):
        return True
