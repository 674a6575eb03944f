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
import re
import threading
import time
import uuid
import xmlrpc.client

import rosgraph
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
from skiros2_world_model.core.advisory_lock import AdvisoryLock
from skiros2_world_model.core.journal import Journal, JournalError, journal_key, ontology_record
from skiros2_world_model.core.ontology import Ontology, OntologyError, QueryBudget
from skiros2_world_model.core.turtle_io import write_atomically
from skiros2_world_model.core.world_model import WorldModel, WorldModelError

__all__ = ["WorldModelServer", "main"]

_TAG = "wm"


class ShuttingDown(WorldModelError):
    """A change requested after the server began to shut down."""


class _RefusingJournal:
    """The recorder of a server whose journal is unusable: every change is refused (it would not survive)."""

    def __init__(self, reason):
        self.reason = reason

    def write(self, context_id, entry):
        raise JournalError(f"{self.reason}; changes are refused because they would not survive a restart (fix "
                           "the folder, or start the server with _journal:=false)")

    def applied(self, context_id, entry):
        pass


_BAD_INPUT = (WorldModelError, DeserializationError, ValueError, KeyError, TypeError)
_SCENE = "scene"
_CONTEXT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_.\-]{0,63}")
_MAX_CONTEXTS = 64
_INDIVIDUAL_SUFFIXES = (".turtle",)  # individuals files; .owl/.ttl/.rdf are ontologies
_ONTOLOGY_SUFFIXES = (".owl", ".ttl", ".rdf")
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
        self.ontology.budget = QueryBudget(float(rospy.get_param("~query_timeout", 2.0)),
                                           int(rospy.get_param("~query_max_rows", 10_000)))
        self.lock = self.ontology.lock
        self.wm = WorldModel(self.ontology, _SCENE)
        self.contexts: dict[str, WorldModel] = {}
        """The contexts of individuals other than the scene (memory contexts), created on first use."""
        self.journal: Journal | None = None
        self._recorder = None  # the journal, or a _RefusingJournal when it is unusable; None without journal
        self._file_contexts: set[str] = set()  # ontology contexts loaded from files (their statements are fixed)
        self._msgs: dict = {}  # scene element id -> WmElement message (kept current by the change listener)
        self._relation_msgs: dict = {}  # (src, pred, dst) -> Relation message (immutable values)
        self._changes = 0
        self._loading = 0
        self._load_lock = threading.Lock()
        self._snapshot_id = ""
        self._mutex = AdvisoryLock(float(rospy.get_param("~lock_lease", 30.0)),
                                   float(rospy.get_param("~lock_wait", 5.0)), self._node_alive)
        self._alive_seen: dict = {}  # node name -> (time checked, alive)
        self._monitor = None
        self._services = []
        self._stopped = False

    # --- start-up -------------------------------------------------------------------------------------------------

    def start(self):
        """Load the ontologies, the scene (or resume it from the journal) and the reasoners, then advertise."""
        onto = self.ontology
        files = []
        for path in ontology_files(self.base_dir, self.workspace_dir):
            try:
                self._file_contexts.add(onto.load_file(path))
                files.append(path)
            except OntologyError as e:  # the server always starts: a broken file is left out, loudly
                log.error(_TAG, f"Ontology file skipped: {e}")
        onto.refresh_hierarchy()
        onto.warm_up()
        resumed = self._setup_scene()
        for entry in self.load_contexts:
            self._load_context_entry(entry, resumed)
        self._load_reasoners()
        self._attach_journal()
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

    def _stores(self) -> dict:
        return {_SCENE: self.wm, **self.contexts}

    def _setup_scene(self) -> bool:
        """Resume the scene and the contexts from the journal, or start from ``~init_scene``. Never raises for
        what is in the journal's files: what cannot be restored is reported and kept aside."""
        resumed = False
        if self.use_journal:
            try:
                self.journal = Journal(self.journal_dir, self._journal_key(), fsync=self.journal_fsync,
                                       compact_every=self.journal_compact_every)
            except JournalError as e:
                self._recorder = _RefusingJournal(str(e))
                log.error(_TAG, f"{e}: the world model starts, but refuses every change (it would be lost at the "
                                "next restart). Fix the folder (~journal_dir) or set ~journal:=false.")
        if self.journal is not None:
            try:
                self.journal.cleanup_others()
            except OSError as e:
                log.warn(_TAG, f"cannot clean up old journals in {self.journal_dir}: {e}")
            if self.journal.has_state() and (self.persistent or not self.journal.is_closed()):
                try:
                    report = self.journal.resume(self._stores(), self.ontology, self._new_context)
                    resumed = True
                    if report.ok:
                        log.info(_TAG, f"Resumed the world model: {report.summary()}")
                    else:
                        log.error(_TAG, f"Resumed the world model WITH LOSSES: {report.summary()}")
                except Exception as e:  # noqa: BLE001 - the server always starts; the files are kept aside
                    kept = self.journal.keep_aside(f"resume failed: {type(e).__name__}: {e}")
                    log.error(_TAG, f"Cannot resume from the journal in {self.journal_dir}: {type(e).__name__}: {e}; "
                                    f"starting afresh (the files are kept in {kept})")
                    self.contexts.clear()
                for wm in self._stores().values():
                    wm.ontology_changed()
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

    def _load_context_entry(self, entry, resumed):
        parts = entry.split()
        if len(parts) != 2:
            log.error(_TAG, f"~load_contexts entry {entry!r} is not '<context_id> <filename>'; skipped")
            return
        ctx, filename = parts
        if resumed and ctx in self.contexts:
            log.info(_TAG, f"Context {ctx} resumed from the journal ({len(self.contexts[ctx])} individuals); "
                           f"{filename} not loaded again")
            return
        try:
            path = self._workspace_path(filename, must_exist=True)
            n = self._context(ctx, create=True).load(path)
            log.info(_TAG, f"Loaded context {ctx} from {path} ({n} individuals)")
        except (WorldModelError, ValueError) as e:
            log.error(_TAG, f"Cannot load context {ctx}: {e}")

    def _attach_journal(self):
        """Record every change of every context from now on (or refuse changes when the journal is unusable)."""
        if self.journal is not None:
            try:
                self.journal.attach(self._stores())
                self._recorder = self.journal
            except (JournalError, OSError) as e:
                self._recorder = _RefusingJournal(f"the journal cannot be written: {e}")
                log.error(_TAG, f"{e}: the world model refuses every change (it would be lost at the next restart); "
                                "fix ~journal_dir or set ~journal:=false")
                self.journal = None
        if isinstance(self._recorder, _RefusingJournal):
            for wm in self._stores().values():
                wm.recorder = self._recorder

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
            if action == "remove":  # what is removed is released (the cache holds current relations only)
                self._relation_msgs.pop((relation["src"], relation["type"], relation["dst"]), None)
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

    def _new_context(self, ctx) -> WorldModel:
        """A new context of individuals (ids from labels, as the original's non-scene contexts)."""
        wm = WorldModel(self.ontology, ctx, label_ids=True)
        self.contexts[ctx] = wm
        return wm

    def _context(self, ctx, create=False) -> WorldModel | None:
        """The store of a context: "" and "scene" are the scene; another context is created on the first change
        (``create``), else None. Raises WorldModelError: a name that cannot be a context."""
        if ctx in ("", _SCENE):
            return self.wm
        wm = self.contexts.get(ctx)
        if wm is not None or not create:
            return wm
        if not isinstance(ctx, str) or not _CONTEXT_NAME.fullmatch(ctx):
            raise WorldModelError(f"{ctx!r} cannot be a context name (letters, digits, '_', '-', '.', starting with a "
                                  "letter, at most 64 characters)")
        if ctx in self.ontology.contexts():
            raise WorldModelError(f"context {ctx!r} holds ontology statements (a file or ontology/modify); "
                                  "individuals go into a context of their own")
        if len(self.contexts) >= _MAX_CONTEXTS:
            raise WorldModelError(f"there are already {_MAX_CONTEXTS} contexts ({sorted(self.contexts)}): "
                                  f"no new context {ctx!r}")
        wm = self._new_context(ctx)
        if self._recorder is self.journal and self.journal is not None:
            self.journal.attach_context(wm)
        elif self._recorder is not None:
            wm.recorder = self._recorder
        log.info(_TAG, f"New context {ctx!r} (created by its first change)")
        return wm

    def _holder(self, eid) -> WorldModel:
        """The store holding ``eid``: the scene first, then the other contexts (context "")."""
        for wm in self._stores().values():
            if wm.has_element(eid):
                return wm
        return self.wm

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
        text = f"{service}: {error}".encode("utf-8", "backslashreplace").decode("utf-8")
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
                if wm is None and action != srvs.WmGetRequest.GET_TEMPLATE:
                    if action == srvs.WmGetRequest.RESOLVE:  # a context that does not exist yet holds nothing
                        return srvs.WmGetResponse(snapshot_id=self._snapshot_id, elements=[])
                    raise WorldModelError(f"no element {req.element.id!r} in context {req.context!r} (the context "
                                          f"is empty; contexts: {[_SCENE, *sorted(self.contexts)]})")
                if req.context == "" and action in (srvs.WmGetRequest.GET, srvs.WmGetRequest.GET_RECURSIVE):
                    wm = self._holder(req.element.id)
                if action == srvs.WmGetRequest.GET:
                    elements = self._msgs_of(wm, [wm.canonical(req.element.id)])
                elif action == srvs.WmGetRequest.GET_TEMPLATE:
                    elements = [self._element_msg(self.wm.get_template_element(req.element.label))]
                elif action == srvs.WmGetRequest.GET_RECURSIVE:
                    ids = wm.get_recursive_ids(req.element.id, req.relation_filter, req.type_filter)
                    elements = self._msgs_of(wm, ids)
                elif action == srvs.WmGetRequest.RESOLVE:
                    template = msg2element(req.element)
                    stores = self._stores().values() if req.context == "" else [wm]
                    elements = [m for store in stores for m in self._msgs_of(store, store.resolve_ids(template))]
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
                action, author = req.action, req.author
                wm = self._context(req.context, create=action == srvs.WmModifyRequest.ADD)
                if wm is None:
                    raise WorldModelError(f"context {req.context!r} holds no elements (a context is created by "
                                          "its first add)")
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

    def _is_ontology_load(self, ctx, path) -> bool:
        """Whether a load into ``ctx`` goes to the ontology: an ontology context, or a new context given an
        ontology file (``.owl``, ``.ttl``, ``.rdf``); everything else holds individuals."""
        if ctx == _SCENE or ctx in self.contexts:
            return False
        with self.lock:
            if ctx in self.ontology.contexts():
                return True
        return os.path.splitext(path)[1].lower() in _ONTOLOGY_SUFFIXES

    def _load(self, ctx, path):
        if self._is_ontology_load(ctx, path):
            self.ontology.load_file(path, ctx)  # parses without the lock; only adding the triples holds it
            with self.lock:
                for wm in self._stores().values():
                    wm.ontology_changed()
                if self.journal is not None:
                    self.journal.record_ontology({"op": "onto_load", "ctx": ctx, "path": path})
            return
        with self._load_lock:
            self._loading += 1
            try:
                graph = self.wm.read_file(path)  # the slow parse holds no lock; syntax errors raise here
                with self.lock:
                    wm = self._context(ctx, create=True)
                if wm is self.wm:
                    self.wm.stop_reasoners()
                    try:
                        self.wm.load(path, author="load_and_save", graph=graph)
                    finally:
                        self.wm.start_reasoners()
                else:
                    wm.load(path, author="load_and_save", graph=graph)
                del graph
            finally:
                self._loading -= 1
            gc.collect()
            gc.freeze()

    def _save(self, ctx, path):
        wm = self._context(ctx)
        if wm is not None:
            if os.path.splitext(path)[1].lower() in _ONTOLOGY_SUFFIXES:
                raise ValueError(f"{os.path.basename(path)!r}: individuals are saved as *.turtle (a file named "
                                 f"{os.path.splitext(path)[1]} in the workspace is loaded as an ontology at every start)")
            wm.save(path)
            return
        with self.lock:
            if ctx not in self.ontology.contexts():
                raise ValueError(f"unknown context {ctx!r} (contexts: {[_SCENE, *sorted(self.contexts)]} and the "
                                 f"ontology's {self.ontology.contexts()})")
            text = self.ontology.context(ctx).serialize(format="turtle")
        write_atomically(path, text)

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
                applied = self._apply_ontology_statements(ctx, statements)
                if applied and self.journal is not None:
                    try:
                        self.journal.record_ontology(ontology_record(ctx, applied))
                    except JournalError:
                        self._revert_ontology_statements(ctx, applied)
                        raise
                elif applied and isinstance(self._recorder, _RefusingJournal):
                    self._revert_ontology_statements(ctx, applied)
                    self._recorder.write(ctx, {})
            return srvs.WoModifyResponse(ok=True)
        except _BAD_INPUT as e:
            self._log_refusal(f"ontology/modify (context {req.context!r}, author {req.author!r}) refused: {e}", e)
            return srvs.WoModifyResponse(ok=False)

    def _apply_ontology_statements(self, ctx, statements) -> list:
        """Apply ``(value, s, p, o)`` statements to an ontology context ("" = the default graph for additions,
        every ontology context for removals); returns those that changed something. Refused, with nothing
        changed: removing what an ontology file or a context of individuals holds, and any change after which an
        element's type, a relation's predicate or an individual a relation points to is no longer defined.
        Call holding the lock."""
        onto = self.ontology
        fixed = {c: onto.context(c) for c in self._file_contexts} | {
            wm.context_id: onto.context(wm.context_id) for wm in self._stores().values()}
        target = onto.graph if not ctx else onto.context(ctx)
        applied = []
        for value, s, p, o in statements:
            triple = (s, p, o)
            if not value:
                holder = next((c for c, g in fixed.items() if triple in g), None)
                if holder is not None and (not ctx or ctx == holder):
                    self._revert_ontology_statements(ctx, applied)
                    what = "the ontology file context" if holder in self._file_contexts else "the context"
                    raise WorldModelError(f"{onto.uri2lightstring(s)} {onto.uri2lightstring(p)} "
                                          f"{onto.uri2lightstring(o)} belongs to {what} {holder!r} and cannot be "
                                          "removed at run time (edit the file, or use wm/modify for individuals); "
                                          "nothing was changed")
            present = triple in target
            if value and not present:
                onto.add_triples([triple], ctx)
                applied.append((value, s, p, o))
            elif not value and present:
                onto.remove_triples([triple], ctx)
                applied.append((value, s, p, o))
        if applied:
            problems = [f"{wm.context_id}: {p}" for wm in self._stores().values() for p in wm.schema_problems()]
            if problems:
                self._revert_ontology_statements(ctx, applied)
                raise WorldModelError("the change would leave the world model with undefined terms (" +
                                      "; ".join(problems[:5]) + "): nothing was changed")
        return applied

    def _revert_ontology_statements(self, ctx, applied):
        onto = self.ontology
        for value, s, p, o in reversed(applied):
            if value:
                onto.remove_triples([(s, p, o)], ctx)
            else:
                onto.add_triples([(s, p, o)], ctx)
        for wm in self._stores().values():
            wm.ontology_changed()

    def _srv_lock(self, req):
        """The advisory lock, owned by the calling node (``callerid``), with a lease (core/advisory_lock.py)."""
        owner = getattr(req, "_connection_header", {}).get("callerid", "unknown")
        ok, why = self._mutex.acquire(owner) if req.data else self._mutex.release(owner)
        if not ok and req.data:
            log.warn(_TAG, f"lock refused to {owner}: {why}")
        return SetBoolResponse(success=ok, message=why)

    def _node_alive(self, name) -> bool:
        """Whether the ROS node ``name`` answers (checked at most once a second per node)."""
        now = time.monotonic()
        seen = self._alive_seen.get(name)
        if seen is not None and now - seen[0] < 1.0:
            return seen[1]
        try:
            uri = rosgraph.Master(rospy.get_name()).lookupNode(name)
            code, _, _ = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(0.5)).getPid(rospy.get_name())
            alive = code == 1
        except Exception:  # noqa: BLE001 - unknown, unreachable or dead: not alive
            alive = False
        if len(self._alive_seen) > 1000:
            self._alive_seen.clear()
        self._alive_seen[name] = (now, alive)
        return alive


class _TimeoutTransport(xmlrpc.client.Transport):
    """An XML-RPC transport whose connections time out (a dead node's port may accept and never answer)."""

    def __init__(self, timeout):
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self._timeout
        return conn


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
