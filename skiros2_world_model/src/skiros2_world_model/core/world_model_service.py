"""The world model service: the ontology, the individuals of every context, the journal and the reasoners,
answering the world model's requests (the ``skiros2_msgs`` request and response messages) without ROS.

The ROS node (``skiros2_world_model.ros.world_model_server``) advertises these handlers as services; the
in-process :class:`~skiros2_world_model.core.local_world_model_interface.LocalWorldModelInterface` calls them
directly. One implementation of every request, whatever the transport. Handlers raise :class:`WorldModelError`
(the message says what was wrong; nothing was changed) or, for the services answering a bool, answer False and
log why. Every handler serializes on the store's lock. Semantics: the package README (services, contexts,
durability, guarantees).
"""

from __future__ import annotations

import gc
import os
import re
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field

import genpy

import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core import world_element
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.ros.utils import DeserializationError, msg2element, serializePropertyMap
from skiros2_common.tools.plugin_loader import PluginLoader

from .advisory_lock import AdvisoryLock
from .journal import Journal, JournalError, ontology_record
from .ontology import Ontology, OntologyError, QueryBudget
from .turtle_io import write_atomically
from .world_model import WorldModel, WorldModelError

__all__ = ["ShuttingDown", "WorldModelConfig", "WorldModelService", "ontology_files"]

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
_ONTOLOGY_SUFFIXES = (".owl", ".ttl", ".rdf")
_FREEZE_EVERY = 1000  # changes between two gc.freeze() calls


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


@dataclass
class WorldModelConfig:
    """What a world model service is made of (the ROS node reads it from its private parameters)."""

    workspace_dir: str = ""
    """The user's ontologies and scenes; ``load_and_save`` reads and writes only inside it."""
    base_dir: str = ""
    """The base ontologies (``skiros2/owl``), loaded first."""
    init_scene: str = ""
    load_contexts: list = field(default_factory=list)
    reasoners_pkgs: list = field(default_factory=list)
    use_journal: bool = True
    journal_dir: str = ""
    journal_key: str = "wm--norun"
    journal_fsync: bool = False
    journal_compact_every: int = 1000
    persistent: bool = False
    query_timeout: float = 2.0
    query_max_rows: int = 10_000
    lock_lease: float = 30.0
    lock_wait: float = 5.0


def _now():
    return genpy.Time.from_sec(time.time())


class WorldModelService:
    """The world model (see the module doc). ``start()`` loads everything; ``shutdown()`` stops it cleanly.

    Args:
        config: what to load and how (:class:`WorldModelConfig`).
        publish: called with every ``WmMonitor`` message (the scene's changes), inside the store's lock.
        now: the stamp of monitor messages (default the wall clock; the ROS node passes ``rospy.Time.now``).
        stop_requested: True once the process is shutting down (changes are refused from then on).
        node_alive: ``node_alive(owner) -> bool`` for the advisory lock (a lock whose owner is gone is free).
        started_at: ``time.monotonic()`` when the process started (for the start-up line); default now.
    """

    def __init__(self, config: WorldModelConfig, publish: Callable | None = None, now: Callable = _now,
                 stop_requested: Callable[[], bool] = lambda: False, node_alive: Callable | None = None,
                 started_at: float | None = None):
        self.config = config
        self._t0 = started_at if started_at is not None else time.monotonic()
        self.base_dir = config.base_dir
        self.workspace_dir = os.path.realpath(os.path.expanduser(config.workspace_dir or config.base_dir))
        self.init_scene = config.init_scene or ""
        self.load_contexts = list(config.load_contexts)
        self.reasoners_pkgs = list(config.reasoners_pkgs)
        self.persistent = config.persistent
        self.use_journal = config.use_journal
        self.journal_dir = config.journal_dir
        self.journal_fsync = config.journal_fsync
        self.journal_compact_every = config.journal_compact_every
        self.ontology = Ontology(default_prefix="skiros")
        self.ontology.budget = QueryBudget(config.query_timeout, config.query_max_rows)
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
        self._publish_cb = publish
        self._monitor_listeners: list[Callable] = []
        self._now = now
        self._stop_requested = stop_requested
        self._mutex = AdvisoryLock(config.lock_lease, config.lock_wait, node_alive)
        self._stopped = False

    @property
    def snapshot_id(self) -> str:
        """The id of the last change of the scene (the monitor's snapshot chain)."""
        return self._snapshot_id

    def add_monitor_listener(self, listener: Callable):
        """Also call ``listener(WmMonitor message)`` for every change of the scene (after ``publish``)."""
        self._monitor_listeners.append(listener)

    def lock_request(self, owner: str, take: bool) -> tuple[bool, str]:
        """The advisory lock (``/wm/lock``): take (or renew) it for ``owner``, or release it."""
        ok, why = self._mutex.acquire(owner) if take else self._mutex.release(owner)
        if not ok and take:
            log.warn(_TAG, f"lock refused to {owner}: {why}")
        return ok, why

    def start(self) -> str:
        """Load the ontologies, the scene (or resume it from the journal) and the reasoners, and publish the first
        monitor message. Returns the start-up summary line (also logged)."""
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
        self._publish("reset", [], None, "wm")
        self.wm.start_reasoners()
        gc.collect()
        gc.freeze()  # the ontology and scene objects are long-lived: keep them out of every GC pass
        triples = len(onto.graph)
        summary = (f"World model ready in {time.monotonic() - self._t0:.2f} s: {len(files)} ontology files "
                   f"({triples} triples), scene of {len(self.wm)} elements"
                   f"{' resumed from the journal' if resumed else ''}, {len(self.contexts)} other contexts, "
                   f"{len(self.wm.reasoners)} reasoners; workspace {self.workspace_dir}")
        log.info(_TAG, summary)
        return summary

    def _stores(self) -> dict:
        return {_SCENE: self.wm, **self.contexts}

    def _setup_scene(self) -> bool:
        """Resume the scene and the contexts from the journal, or start from ``~init_scene``. Never raises for
        what is in the journal's files: what cannot be restored is reported and kept aside."""
        resumed = False
        if self.use_journal:
            try:
                self.journal = Journal(self.journal_dir, self.config.journal_key, fsync=self.journal_fsync,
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
        if self.reasoners_pkgs:  # elements in this process use these instances, not fresh ones
            registry.loaded = True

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
        msg = msgs.WmMonitor(prev_snapshot_id=self._snapshot_id, snapshot_id=new_id, stamp=self._now(),
                             author=author, action=action, elements=element_msgs,
                             relation=[relation] if relation is not None else [])
        self._snapshot_id = new_id
        for publish in ([self._publish_cb] if self._publish_cb is not None else []) + self._monitor_listeners:
            try:
                publish(msg)
            except Exception:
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
        return self._stopped or self._stop_requested()

    def _refuse_when_stopping(self):
        """Raises ShuttingDown once shutdown began: changes then would reach neither the journal nor the monitor."""
        if self._stopping():
            raise ShuttingDown("the world model server is shutting down: nothing was changed")

    @staticmethod
    def _log_refusal(text, error):
        """A refused request is a warning, except while shutting down (clients cleaning up then are expected)."""
        (log.debug if isinstance(error, ShuttingDown) else log.warn)(_TAG, text)

    def _fail(self, service, error):
        """The error a handler raises for a refused request (logged as a warning; see :meth:`_log_refusal`)."""
        text = f"{service}: {error}".encode("utf-8", "backslashreplace").decode("utf-8")
        self._log_refusal(text, error)
        failure = ShuttingDown(text) if isinstance(error, ShuttingDown) else WorldModelError(text)
        return failure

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

    def get(self, req):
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

    def modify(self, req):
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

    def set_relation(self, req):
        r = req.relation
        try:
            self._refuse_when_stopping()
            self.wm.set_relation(r.subjectId, r.predicate, r.objectId, req.value, req.author)
            return srvs.WmSetRelationResponse(ok=True)
        except _BAD_INPUT as e:
            self._log_refusal(f"scene/set_relation {r.subjectId}-{r.predicate}-{r.objectId} refused: {e}", e)
            return srvs.WmSetRelationResponse(ok=False)

    def query_relations(self, req):
        r = req.relation
        try:
            rel = self._relation_msg
            with self.lock:
                found = [rel(*t) for t in self.wm.get_relation_triples(r.subjectId, r.predicate, r.objectId)]
            return srvs.WmQueryRelationsResponse(matches=found)
        except _BAD_INPUT as e:
            raise self._fail(f"scene/query_relations {r.subjectId}-{r.predicate}-{r.objectId}", e) from None

    def load_and_save(self, req):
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

    def ontology_query(self, req):
        try:
            return srvs.WoQueryResponse(answer=self.ontology.query(req.query_string, req.context, req.cut_prefix))
        except _BAD_INPUT as e:
            raise self._fail("ontology/query", e) from None

    def ontology_modify(self, req):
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
