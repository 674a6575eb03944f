"""The world model server node (``wm``): the ontology, the scene and the reasoners served over ROS.

Services (reference §2.3, §4.4): ``~get``, ``~modify``, ``~scene/set_relation``, ``~scene/query_relations``,
``~load_and_save``, ``~ontology/query``, ``~ontology/modify``, ``~lock``; latched topic ``~monitor`` (every change,
with the snapshot-id chain). Parameters: ``~workspace_dir``, ``~init_scene``, ``~verbose``, ``~load_contexts``,
``~reasoners_pkgs``, ``~journal``, ``~journal_dir``, ``~journal_fsync``, ``~journal_compact_every``, ``~persistent``.

Bad requests are answered with an error naming what was wrong (``rospy.ServiceException``; services answering a
bool answer False and log the reason); the server keeps running and the world model is unchanged. rospy runs
every service connection in its own thread: all handlers serialize on the store's lock.
"""

from __future__ import annotations

import gc
import os
import tempfile
import threading
import time
import uuid

import rospkg
import rospy
from std_srvs.srv import SetBool, SetBoolResponse

import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core import world_element
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.ros.utils import DeserializationError, msg2element, serializePropertyMap
from skiros2_common.tools.plugin_loader import PluginLoader
from skiros2_world_model.core.journal import Journal, JournalError, journal_key, ontology_record
from skiros2_world_model.core.ontology import Ontology, OntologyError
from skiros2_world_model.core.world_model import WorldModel, WorldModelError

__all__ = ["WorldModelServer", "main"]

_TAG = "wm"


class ShuttingDown(WorldModelError):
    """A change requested after the server began to shut down."""


_BAD_INPUT = (WorldModelError, OntologyError, DeserializationError, JournalError, ValueError, KeyError, TypeError)
_SCENE = "scene"
_FREEZE_EVERY = 1000  # changes between two gc.freeze() calls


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


def ontology_files(*folders) -> list[str]:
    """The ``*.owl`` and ``*.ttl`` files below the folders, each file once (scenes, ``*.turtle``, are left out)."""
    seen, files = set(), []
    for folder in folders:
        if not folder or not os.path.isdir(folder):
            continue
        for root, dirs, names in os.walk(folder):
            dirs.sort()
            for name in sorted(names):
                if os.path.splitext(name)[1].lower() in (".owl", ".ttl"):
                    path = os.path.join(root, name)
                    real = os.path.realpath(path)
                    if real not in seen:
                        seen.add(real)
                        files.append(path)
    return files


class WorldModelServer:
    """The world model server. ``start()`` loads everything and advertises; ``shutdown()`` stops it cleanly.

    Args:
        started_at: ``time.monotonic()`` when the process started (for the start-up line); default now.
    """

    def __init__(self, started_at: float | None = None):
        self._t0 = started_at if started_at is not None else time.monotonic()
        self.verbose = bool(rospy.get_param("~verbose", False))
        if self.verbose:
            log.set_level("debug")
        try:
            default_ws = os.path.join(rospkg.RosPack().get_path("skiros2"), "owl")
        except rospkg.ResourceNotFound:
            default_ws = ""
        self.base_dir = default_ws
        self.workspace_dir = os.path.realpath(os.path.expanduser(rospy.get_param("~workspace_dir", "") or default_ws))
        self.init_scene = rospy.get_param("~init_scene", "") or ""
        self.load_contexts = _as_list(rospy.get_param("~load_contexts", []), "~load_contexts")
        self.reasoners_pkgs = _as_list(rospy.get_param("~reasoners_pkgs", []), "~reasoners_pkgs")
        self.persistent = bool(rospy.get_param("~persistent", False))
        self.use_journal = bool(rospy.get_param("~journal", True))
        ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
        self.journal_dir = rospy.get_param("~journal_dir", "") or os.path.join(ros_home, "skiros2", "wm_journal")
        self.journal_fsync = bool(rospy.get_param("~journal_fsync", False))
        self.journal_compact_every = int(rospy.get_param("~journal_compact_every", 1000))
        self.ontology = Ontology(default_prefix="skiros")
        self.lock = self.ontology.lock
        self.wm = WorldModel(self.ontology, _SCENE)
        self.contexts: dict[str, WorldModel] = {}
        self.journal: Journal | None = None
        self._msgs: dict = {}  # scene element id -> WmElement message (kept current by the change listener)
        self._relation_msgs: dict = {}  # (src, pred, dst) -> Relation message (immutable values)
        self._changes = 0
        self._loading = 0
        self._load_lock = threading.Lock()
        self._snapshot_id = ""
        self._mutex = threading.Lock()
        self._monitor = None
        self._services = []
        self._stopped = False

    # --- start-up -------------------------------------------------------------------------------------------------

    def start(self):
        """Load the ontologies, the scene (or resume it from the journal) and the reasoners, then advertise."""
        onto = self.ontology
        files = ontology_files(self.base_dir, self.workspace_dir)
        for path in files:
            onto.load_file(path)
        onto.refresh_hierarchy()
        onto.warm_up()
        resumed = self._setup_scene()
        for entry in self.load_contexts:
            self._load_context_entry(entry)
        self._load_reasoners()
        if self.journal is not None:
            try:
                self.journal.attach(self.wm)
            except (JournalError, OSError) as e:
                log.error(_TAG, f"{e}: running WITHOUT a journal (changes do not survive a crash)")
                self.wm.recorder = self.journal = None
        self.wm.add_listener(self._on_change)
        self._monitor = rospy.Publisher("~monitor", msgs.WmMonitor, queue_size=20, latch=True)
        self._publish("reset", [], None, "wm")
        self._advertise()
        self.wm.start_reasoners()
        rospy.core.add_preshutdown_hook(self.shutdown)
        gc.collect()
        gc.freeze()  # the ontology and scene objects are long-lived: keep them out of every GC pass
        triples = len(onto.graph)
        log.info(_TAG, f"World model ready in {time.monotonic() - self._t0:.2f} s: {len(files)} ontology files "
                       f"({triples} triples), scene of {len(self.wm)} elements"
                       f"{' resumed from the journal' if resumed else ''}, {len(self.contexts)} other contexts, "
                       f"{len(self.wm.reasoners)} reasoners; workspace {self.workspace_dir}")

    def _journal_key(self):
        try:
            run_id = rospy.get_param("/run_id", "")
        except Exception:  # noqa: BLE001 - no parameter server: a key without run id
            run_id = ""
        return journal_key(rospy.get_name(), str(run_id), self.persistent)

    def _setup_scene(self) -> bool:
        resumed = False
        if self.use_journal:
            try:
                self.journal = Journal(self.journal_dir, self._journal_key(), fsync=self.journal_fsync,
                                       compact_every=self.journal_compact_every)
            except JournalError as e:
                log.error(_TAG, f"{e}: running WITHOUT a journal (changes do not survive a crash)")
        if self.journal is not None:
            try:
                self.journal.cleanup_others()
            except OSError as e:
                log.warn(_TAG, f"cannot clean up old journals in {self.journal_dir}: {e}")
            if self.journal.has_state() and (self.persistent or not self.journal.is_closed()):
                try:
                    n = self.journal.resume(self.wm, self.ontology)
                    self.wm.ontology_changed()
                    resumed = True
                    log.info(_TAG, f"Resumed the scene from {self.journal.snapshot_path} and {n} journal records"
                                   f"{f' ({self.journal.replay_errors} skipped)' if self.journal.replay_errors else ''}")
                except (WorldModelError, OntologyError, JournalError, OSError) as e:
                    log.error(_TAG, f"Cannot resume from the journal in {self.journal_dir}: {e}; starting afresh")
            else:
                self.journal.discard()
        if not resumed:
            self.wm.reset("skiros:blank_scene")
            if self.init_scene:
                try:
                    path = self._workspace_path(self.init_scene, must_exist=True)
                    n = self.wm.load(path)
                    log.info(_TAG, f"Loaded the scene {path} ({n} elements)")
                except (WorldModelError, ValueError) as e:
                    log.error(_TAG, f"Cannot load ~init_scene: {e}; the scene holds only its root")
                    self.wm.reset("skiros:blank_scene")
        return resumed

    def _load_context_entry(self, entry):
        parts = entry.split()
        if len(parts) != 2:
            log.error(_TAG, f"~load_contexts entry {entry!r} is not '<context_id> <filename>'; skipped")
            return
        ctx, filename = parts
        try:
            path = self._workspace_path(filename, must_exist=True)
            wm = self.contexts.get(ctx) or WorldModel(self.ontology, ctx, label_ids=True)
            n = wm.load(path)
            self.contexts[ctx] = wm
            log.info(_TAG, f"Loaded context {ctx} from {path} ({n} individuals)")
        except (WorldModelError, ValueError) as e:
            log.error(_TAG, f"Cannot load context {ctx}: {e}")

    def _load_reasoners(self):
        loader = PluginLoader()
        for package in self.reasoners_pkgs:
            try:
                found = loader.load(package, DiscreteReasoner)
            except ImportError as e:
                log.warn(_TAG, f"Reasoner package {package!r} not loaded: {e}")
                continue
            if not found:
                log.warn(_TAG, f"Package {package!r} holds no reasoner (no leaf subclass of DiscreteReasoner)")
        registry = world_element.reasoners
        for cls in loader:
            try:
                reasoner = cls()
            except Exception as e:
                log.error(_TAG, f"Reasoner {cls.__name__} cannot be created: {type(e).__name__}: {e}")
                continue
            registry.register(reasoner)
            self.wm.add_reasoner(reasoner)
            log.info(_TAG, f"Loaded reasoner {cls.__name__} ({cls.__module__})")
        registry.loaded = True  # elements in this process use these instances, not fresh ones

    def _advertise(self):
        # ~get last: clients take /wm/get as the sign that the server is up, so every other service is there by then
        specs = [("~modify", srvs.WmModify, self._srv_modify),
                 ("~scene/set_relation", srvs.WmSetRelation, self._srv_set_relation),
                 ("~scene/query_relations", srvs.WmQueryRelations, self._srv_query_relations),
                 ("~load_and_save", srvs.WoLoadAndSave, self._srv_load_and_save),
                 ("~ontology/query", srvs.WoQuery, self._srv_ontology_query),
                 ("~ontology/modify", srvs.WoModify, self._srv_ontology_modify),
                 ("~lock", SetBool, self._srv_lock), ("~get", srvs.WmGet, self._srv_get)]
        self._services = [rospy.Service(name, cls, handler) for name, cls, handler in specs]

    def shutdown(self, reason: str = ""):
        """Stop the reasoners and close the journal (a signal ends the run: the journal is marked closed)."""
        if self._stopped:
            return
        self._stopped = True
        log.info(_TAG, f"Shutting down ({reason or 'requested'}): changes are refused from now on")
        self.wm.stop_reasoners()
        if self.journal is not None:
            clean = str(reason).startswith("signal")
            try:
                self.journal.close(clean=clean)
                log.info(_TAG, f"Journal compacted ({'run ended' if clean else 'kept for a respawn'}): {reason}")
            except (JournalError, OSError) as e:
                log.error(_TAG, f"Cannot close the journal: {e}")

    # --- changes -> monitor ---------------------------------------------------------------------------------------

    def _publish(self, action, element_msgs, relation, author):
        new_id = uuid.uuid4().hex
        msg = msgs.WmMonitor(prev_snapshot_id=self._snapshot_id, snapshot_id=new_id, stamp=rospy.Time.now(),
                             author=author, action=action, elements=element_msgs,
                             relation=[relation] if relation is not None else [])
        self._snapshot_id = new_id
        if self._monitor is not None:
            try:
                self._monitor.publish(msg)
            except rospy.ROSException:
                if not self._stopping():    # a change that was under way when shutdown closed the topic
                    raise

    def _relation_msg(self, s, p, d):
        key = (s, p, d)
        m = self._relation_msgs.get(key)
        if m is None:
            if len(self._relation_msgs) > 200_000:
                self._relation_msgs.clear()
            m = self._relation_msgs[key] = msgs.Relation(s, p, d)
        return m

    def _element_msg(self, e):
        """``skiros2_common.ros.utils.element2msg``, with cached relation messages."""
        rel = self._relation_msg
        return msgs.WmElement(e.id, e.type, e.label, serializePropertyMap(e._properties),
                              [rel(r["src"], r["type"], r["dst"]) for r in e._relations])

    def _on_change(self, action, elements, relation, author):
        """Scene change listener (inside the store's lock): keeps the message cache current, publishes."""
        cache = self._msgs
        self._changes += 1
        if self._changes % _FREEZE_EVERY == 0 and not self._loading:
            # long-lived scene objects leave the collector's passes (see start); the collection first frees the
            # garbage there is, so only live objects are frozen (no load's parsed graph is alive: not loading)
            gc.collect()
            gc.freeze()
        if relation is not None:
            cache.pop(relation["src"], None)
            cache.pop(relation["dst"], None)
            self._publish(action, [], self._relation_msg(relation["src"], relation["type"], relation["dst"]), author)
            return
        if action == "reset":
            cache.clear()
            self._publish(action, [], None, author)
            return
        element_msgs = []
        for e in elements:
            m = self._element_msg(e)
            element_msgs.append(m)
            if action in ("add", "update"):
                cache[e.id] = m
            else:
                cache.pop(e.id, None)
        self._publish(action, element_msgs, None, author)

    def _scene_msg(self, eid):
        """The message of a scene element (cached)."""
        m = self._msgs.get(eid)
        if m is None or eid not in self.wm:
            m = self._element_msg(self.wm.get_element(eid))
            self._msgs[m.id] = m
        return m

    # --- helpers ---------------------------------------------------------------------------------------------------

    def _context(self, ctx) -> WorldModel:
        if ctx in ("", _SCENE):
            return self.wm
        wm = self.contexts.get(ctx)
        if wm is None:
            raise WorldModelError(f"unknown context {ctx!r} (known: {[_SCENE, *sorted(self.contexts)]})")
        return wm

    def _msgs_of(self, wm, ids):
        if wm is self.wm:
            return [self._scene_msg(i) for i in ids]
        return [self._element_msg(e) for e in wm.get_elements(ids)]

    def _result_msgs(self, wm, elements):
        if wm is self.wm:
            cache = self._msgs
            return [cache.get(e.id) or self._element_msg(e) for e in elements]
        return [self._element_msg(e) for e in elements]

    def _stopping(self):
        """True once shutdown was requested (rospy closes the topics before the shutdown hooks run)."""
        return self._stopped or rospy.core.is_shutdown_requested()

    def _refuse_when_stopping(self):
        """Raises ShuttingDown once shutdown began: changes then would reach neither the journal nor the monitor."""
        if self._stopping():
            raise ShuttingDown("the world model server is shutting down: nothing was changed")

    @staticmethod
    def _log_refusal(text, error):
        """A refused request is a warning, except while shutting down (clients cleaning up then are expected)."""
        (log.debug if isinstance(error, ShuttingDown) else log.warn)(_TAG, text)

    def _fail(self, service, error):
        text = f"{service}: {error}"
        self._log_refusal(text, error)
        return rospy.ServiceException(text)

    def _workspace_path(self, filename, must_exist=False) -> str:
        """``filename`` inside ``~workspace_dir``. Raises ValueError: the path leaves the workspace."""
        if not filename:
            filename = "scene.turtle"
        root = self.workspace_dir
        path = os.path.realpath(os.path.join(root, os.path.expanduser(filename)))
        if os.path.commonpath([root, path]) != root:
            raise ValueError(f"{filename!r} is outside the workspace {root} (relative paths without '..' only)")
        if must_exist and not os.path.isfile(path):
            raise ValueError(f"{filename!r}: no such file in the workspace {root}")
        return path

    # --- services ----------------------------------------------------------------------------------------------------

    def _srv_get(self, req):
        try:
            with self.lock:
                wm = self._context(req.context)
                action = req.action
                if action == srvs.WmGetRequest.GET:
                    elements = self._msgs_of(wm, [wm.canonical(req.element.id)]) if wm is self.wm else \
                        [self._element_msg(wm.get_element(req.element.id))]
                elif action == srvs.WmGetRequest.GET_TEMPLATE:
                    elements = [self._element_msg(wm.get_template_element(req.element.label))]
                elif action == srvs.WmGetRequest.GET_RECURSIVE:
                    ids = wm.get_recursive_ids(req.element.id, req.relation_filter, req.type_filter)
                    elements = self._msgs_of(wm, ids)
                elif action == srvs.WmGetRequest.RESOLVE:
                    elements = self._msgs_of(wm, wm.resolve_ids(msg2element(req.element)))
                else:
                    raise WorldModelError(f"unknown action {action!r} (get, get_template, resolve, get_recursive)")
                return srvs.WmGetResponse(snapshot_id=self._snapshot_id, elements=elements)
        except _BAD_INPUT as e:
            raise self._fail(f"get {req.action} {req.element.id or req.element.label or req.element.type}", e) from None

    def _srv_modify(self, req):
        try:
            self._refuse_when_stopping()
            elements = [msg2element(m) for m in req.elements]
            with self.lock:
                wm = self._context(req.context)
                action, author = req.action, req.author
                if action == srvs.WmModifyRequest.ADD:
                    result = self._result_msgs(wm, wm.add_elements(elements, author))
                elif action == srvs.WmModifyRequest.UPDATE:
                    result = self._result_msgs(wm, wm.update_elements(elements, author))
                elif action == srvs.WmModifyRequest.UPDATE_PROPERTIES:
                    result = self._result_msgs(wm, wm.update_properties_many(elements, author,
                                                                             req.type_filter or None))
                elif action == srvs.WmModifyRequest.REMOVE:
                    wm.remove_elements([e.id for e in elements], author)
                    result = list(req.elements)
                elif action == srvs.WmModifyRequest.REMOVE_RECURSIVE:
                    wm.remove_recursive_many([e.id for e in elements], author, req.relation_filter, req.type_filter)
                    result = list(req.elements)
                else:
                    raise WorldModelError(f"unknown action {action!r} (add, update, update_properties, remove, "
                                          "remove_recursive)")
                return srvs.WmModifyResponse(elements=result)
        except _BAD_INPUT as e:
            what = ", ".join(m.id or m.type for m in req.elements[:3]) + (" ..." if len(req.elements) > 3 else "")
            raise self._fail(f"modify {req.action} [{what}]", e) from None

    def _srv_set_relation(self, req):
        r = req.relation
        try:
            self._refuse_when_stopping()
            self.wm.set_relation(r.subjectId, r.predicate, r.objectId, req.value, req.author)
            return srvs.WmSetRelationResponse(ok=True)
        except _BAD_INPUT as e:
            self._log_refusal(f"scene/set_relation {r.subjectId}-{r.predicate}-{r.objectId} refused: {e}", e)
            return srvs.WmSetRelationResponse(ok=False)

    def _srv_query_relations(self, req):
        r = req.relation
        try:
            rel = self._relation_msg
            with self.lock:
                found = [rel(*t) for t in self.wm.get_relation_triples(r.subjectId, r.predicate, r.objectId)]
            return srvs.WmQueryRelationsResponse(matches=found)
        except _BAD_INPUT as e:
            raise self._fail(f"scene/query_relations {r.subjectId}-{r.predicate}-{r.objectId}", e) from None

    def _srv_load_and_save(self, req):
        try:
            ctx = req.context or _SCENE
            if req.action == srvs.WoLoadAndSaveRequest.LOAD:
                self._refuse_when_stopping()
                path = self._workspace_path(req.filename, must_exist=True)
                self._load(ctx, path)
            elif req.action == srvs.WoLoadAndSaveRequest.SAVE:
                path = self._workspace_path(req.filename)
                self._save(ctx, path)
            else:
                raise ValueError(f"unknown action {req.action!r} (load, save)")
            log.info(_TAG, f"load_and_save: {req.action} {ctx} {path}")
            return srvs.WoLoadAndSaveResponse(ok=True)
        except (*_BAD_INPUT, OSError) as e:
            self._log_refusal(f"load_and_save {req.action} {req.filename!r} (context {req.context!r}) refused: {e}", e)
            return srvs.WoLoadAndSaveResponse(ok=False)

    def _load(self, ctx, path):
        if ctx == _SCENE:
            with self._load_lock:
                self._loading += 1
                try:
                    graph = self.wm.read_file(path)  # the slow parse holds no lock; syntax errors raise here
                    self.wm.stop_reasoners()
                    try:
                        self.wm.load(path, author="load_and_save", graph=graph)
                    finally:
                        self.wm.start_reasoners()
                    del graph
                finally:
                    self._loading -= 1
                gc.collect()
                gc.freeze()
        elif ctx in self.contexts:
            self.contexts[ctx].load(path)
        else:
            with self.lock:
                self.ontology.load_file(path, ctx)
                self.wm.ontology_changed()
                if self.journal is not None:
                    self.journal.record_ontology({"op": "onto_load", "ctx": ctx, "path": path})

    def _save(self, ctx, path):
        if ctx == _SCENE or ctx in self.contexts:
            self._context(ctx).save(path)
            return
        with self.lock:
            if ctx not in self.ontology.contexts():
                raise ValueError(f"unknown context {ctx!r}")
            text = self.ontology.context(ctx).serialize(format="turtle")
        folder = os.path.dirname(path)
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)

    def _srv_ontology_query(self, req):
        try:
            return srvs.WoQueryResponse(answer=self.ontology.query(req.query_string, req.context, req.cut_prefix))
        except _BAD_INPUT as e:
            raise self._fail("ontology/query", e) from None

    def _srv_ontology_modify(self, req):
        try:
            self._refuse_when_stopping()
            ctx = req.context
            if ctx == _SCENE or ctx in self.contexts:
                raise ValueError(f"context {ctx!r} holds individuals: change it with wm/modify and "
                                 "wm/scene/set_relation")
            with self.lock:
                terms = self.ontology.lightstring2uri
                statements = [(st.value, terms(st.relation.subjectId), terms(st.relation.predicate),
                               terms(st.relation.objectId)) for st in req.statements]
                for value, s, p, o in statements:
                    if value:
                        self.ontology.add_triples([(s, p, o)], ctx)
                    else:
                        self.ontology.remove_triples([(s, p, o)], ctx)
                self.wm.ontology_changed()
                for wm in self.contexts.values():
                    wm.ontology_changed()
                if self.journal is not None and statements:
                    self.journal.record_ontology(ontology_record(ctx, statements))
            return srvs.WoModifyResponse(ok=True)
        except _BAD_INPUT as e:
            self._log_refusal(f"ontology/modify (context {req.context!r}, author {req.author!r}) refused: {e}", e)
            return srvs.WoModifyResponse(ok=False)

    def _srv_lock(self, req):
        if req.data:
            self._mutex.acquire()
            return SetBoolResponse(success=True, message="")
        if not self._mutex.locked():
            return SetBoolResponse(success=False, message="Mutex already unlocked.")
        self._mutex.release()
        return SetBoolResponse(success=True, message="")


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
