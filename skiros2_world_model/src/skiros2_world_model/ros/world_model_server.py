"""The world model server node (``wm``): the world model service (core/world_model_service.py) over ROS.

Services (reference §2.3, §4.4): ``~get``, ``~modify``, ``~scene/set_relation``, ``~scene/query_relations``,
``~load_and_save``, ``~ontology/query``, ``~ontology/modify``, ``~lock``; latched topic ``~monitor`` (every change,
with the snapshot-id chain). Parameters: ``~workspace_dir``, ``~init_scene``, ``~verbose``, ``~load_contexts``,
``~reasoners_pkgs``, ``~journal``, ``~journal_dir``, ``~journal_fsync``, ``~journal_compact_every``, ``~persistent``,
``~query_timeout``, ``~query_max_rows``, ``~lock_lease``, ``~lock_wait``.

Bad requests are answered with an error naming what was wrong (``rospy.ServiceException``; services answering a
bool answer False and log the reason); the server keeps running and the world model is unchanged. rospy runs
every service connection in its own thread: all handlers serialize on the store's lock.
"""

from __future__ import annotations

import os
import time
import xmlrpc.client

import rosgraph
import rospkg
import rospy
from std_srvs.srv import SetBool, SetBoolResponse

import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.ros.graph import TimeoutTransport
from skiros2_world_model.core.journal import JournalError, journal_key
from skiros2_world_model.core.ontology import OntologyError
from skiros2_world_model.core.world_model import WorldModelError
from skiros2_world_model.core.world_model_service import WorldModelConfig, WorldModelService, ontology_files

__all__ = ["WorldModelServer", "main", "ontology_files"]

_TAG = "wm"


def _as_list(value, what):
    """A list parameter given as a list, a YAML/JSON list text, or a comma/space separated string."""
    if value in (None, ""):
        return []
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value]
    if isinstance(value, str):
        text = value.strip()
        if text.startswith("["):
            import yaml

            try:
                loaded = yaml.safe_load(text)
            except yaml.YAMLError as e:
                raise ValueError(f"parameter {what}: {e}") from None
            return [str(v) for v in (loaded or [])]
        return [v for v in text.replace(",", " ").split() if v]
    raise ValueError(f"parameter {what} must be a list, got {value!r}")


def config_from_params() -> WorldModelConfig:
    """The service's configuration from the node's private parameters (see the module doc)."""
    try:
        base = os.path.join(rospkg.RosPack().get_path("skiros2"), "owl")
    except rospkg.ResourceNotFound:
        base = ""
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    persistent = bool(rospy.get_param("~persistent", False))
    try:
        run_id = rospy.get_param("/run_id", "")
    except Exception:  # noqa: BLE001 - no parameter server: a key without run id
        run_id = ""
    return WorldModelConfig(
        workspace_dir=rospy.get_param("~workspace_dir", "") or base, base_dir=base,
        init_scene=rospy.get_param("~init_scene", "") or "",
        load_contexts=_as_list(rospy.get_param("~load_contexts", []), "~load_contexts"),
        reasoners_pkgs=_as_list(rospy.get_param("~reasoners_pkgs", []), "~reasoners_pkgs"),
        use_journal=bool(rospy.get_param("~journal", True)),
        journal_dir=rospy.get_param("~journal_dir", "") or os.path.join(ros_home, "skiros2", "wm_journal"),
        journal_key=journal_key(rospy.get_name(), str(run_id), persistent), persistent=persistent,
        journal_fsync=bool(rospy.get_param("~journal_fsync", False)),
        journal_compact_every=int(rospy.get_param("~journal_compact_every", 1000)),
        query_timeout=float(rospy.get_param("~query_timeout", 2.0)),
        query_max_rows=int(rospy.get_param("~query_max_rows", 10_000)),
        lock_lease=float(rospy.get_param("~lock_lease", 30.0)), lock_wait=float(rospy.get_param("~lock_wait", 5.0)))


class WorldModelServer:
    """The node: a :class:`WorldModelService` with ROS services and the ``~monitor`` topic.

    ``start()`` loads everything and advertises (``~get`` last); ``shutdown()`` (a pre-shutdown hook) stops it.

    Args:
        started_at: ``time.monotonic()`` when the process started (for the start-up line); default now.
    """

    def __init__(self, started_at: float | None = None):
        if rospy.get_param("~verbose", False):
            log.set_level("debug")
        self._monitor = None
        self._alive_seen: dict = {}  # node name -> (time checked, alive)
        self.service = WorldModelService(config_from_params(), publish=self._publish, now=rospy.Time.now,
                                         stop_requested=rospy.core.is_shutdown_requested,
                                         node_alive=self._node_alive, started_at=started_at)
        self._services = []

    def _publish(self, msg):
        if self._monitor is not None:
            self._monitor.publish(msg)

    def start(self):
        """Load the service, then publish its first monitor message and advertise every service."""
        self._monitor = rospy.Publisher("~monitor", msgs.WmMonitor, queue_size=20, latch=True)
        self.service.start()
        service = self.service
        # ~get last: clients take /wm/get as the sign that the server is up, so every other service is there by then
        specs = [("~modify", srvs.WmModify, _raising(service.modify)),
                 ("~scene/set_relation", srvs.WmSetRelation, service.set_relation),
                 ("~scene/query_relations", srvs.WmQueryRelations, _raising(service.query_relations)),
                 ("~load_and_save", srvs.WoLoadAndSave, service.load_and_save),
                 ("~ontology/query", srvs.WoQuery, _raising(service.ontology_query)),
                 ("~ontology/modify", srvs.WoModify, service.ontology_modify),
                 ("~lock", SetBool, self._srv_lock), ("~get", srvs.WmGet, _raising(service.get))]
        self._services = [rospy.Service(name, cls, handler) for name, cls, handler in specs]
        rospy.core.add_preshutdown_hook(self.shutdown)

    def shutdown(self, reason: str = ""):
        """Stop the reasoners and close the journal (a signal ends the run: the journal is marked closed)."""
        self.service.shutdown(reason)

    def _srv_lock(self, req):
        """The advisory lock, owned by the calling node (``callerid``), with a lease (core/advisory_lock.py)."""
        owner = getattr(req, "_connection_header", {}).get("callerid", "unknown")
        ok, why = self.service.lock_request(owner, bool(req.data))
        return SetBoolResponse(success=ok, message=why)

    def _node_alive(self, name) -> bool:
        """Whether the ROS node ``name`` answers (checked at most once a second per node)."""
        now = time.monotonic()
        seen = self._alive_seen.get(name)
        if seen is not None and now - seen[0] < 1.0:
            return seen[1]
        try:
            uri = rosgraph.Master(rospy.get_name()).lookupNode(name)
            code, _, _ = xmlrpc.client.ServerProxy(uri, transport=TimeoutTransport(0.5)).getPid(rospy.get_name())
            alive = code == 1
        except Exception:  # noqa: BLE001 - unknown, unreachable or dead: not alive
            alive = False
        if len(self._alive_seen) > 1000:
            self._alive_seen.clear()
        self._alive_seen[name] = (now, alive)
        return alive


def _raising(handler):
    """A service handler whose refusals (WorldModelError) become rospy.ServiceException with their message."""
    def serve(req):
        try:
            return handler(req)
        except WorldModelError as e:
            raise rospy.ServiceException(str(e)) from None
    return serve


def main(started_at: float | None = None):
    """Entry point of the ``world_model_server_node`` script: node ``wm`` (unless remapped)."""
    rospy.init_node("wm")
    server = WorldModelServer(started_at)
    try:
        server.start()
    except (OntologyError, WorldModelError, JournalError, ValueError, OSError) as e:
        log.fatal(_TAG, f"World model server cannot start: {e}")
        raise SystemExit(1) from None
    rospy.spin()
