"""A copy of scene elements kept coherent from the world model's monitor messages (no ROS needed).

The client interfaces answer ``get_element`` from it when made with a cache (``make_cache=True``). Elements enter
it from monitor messages (add, update) and from answers of the server taken while the cache is in step with the
server (the answer's ``snapshot_id`` is the last one the cache has seen). It is cleared when the snapshot chain has
a gap (``prev_snapshot_id`` is not the last id seen) and on ``reset``; removed elements are dropped and both ends of
a changed relation are dropped when their cached copy does not show the change. Elements this process changed are
kept out until an answer in step with the cache brings them back, so a client always reads its own writes.
"""

import copy
import threading

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
from skiros2_common.core.property import Property
from skiros2_common.core.world_element import SELF, Element

__all__ = ["MonitorHub", "SceneCache", "clone_element"]

_NEVER = "\x00never"   # a snapshot id no message has: the cache takes nothing from the server until in step again


# --- fast copies of elements ---------------------------------------------------------------------
def _clone_property(prop):
    clone = Property.__new__(Property)
    clone.__dict__ = prop.__dict__.copy()
    values = prop._values
    if values and isinstance(values[0], (dict, list)):
        clone._values = copy.deepcopy(values)
    else:
        clone._values = list(values)
    return clone


def clone_element(e):
    """A copy of an element that shares nothing mutable with it (much faster than copy.deepcopy)."""
    clone = Element.__new__(Element)
    clone.__dict__ = e.__dict__.copy()
    clone._properties = {k: _clone_property(p) for k, p in e._properties.items()}
    clone._relations = [dict(r) for r in e._relations]
    clone._local_relations = []
    return clone


def _relation_triples(entry, eid):
    """The relations of a cached entry (Element or WmElement message) as (src, pred, dst), "-1" replaced by ``eid``."""
    if isinstance(entry, Element):
        rels = ((r["src"], r["type"], r["dst"]) for r in entry._relations)
    else:
        rels = ((r.subjectId, r.predicate, r.objectId) for r in entry.relations)
    return {(eid if s == SELF else s, p, eid if o == SELF else o) for s, p, o in rels}


class SceneCache:
    """A copy of scene elements kept coherent from ``wm/monitor`` messages (thread-safe, no ROS needed).

    Feed every monitor message to :meth:`on_monitor`; :meth:`get` answers a copy of a cached element
    or None. :meth:`store` takes elements from a server answer only when that answer's snapshot id is
    the last one the cache has seen. :meth:`invalidate` drops elements this process has changed and
    keeps them out of the cache until a server answer in step with the cache brings them back.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._elements = {}          # id -> Element, or the WmElement message (decoded on first get)
        self._dirty = set()
        self.last_snapshot_id = ""
        self.message_count = 0
        self.clear_count = 0
        self.hits = 0
        self.misses = 0

    def __len__(self):
        return len(self._elements)

    def __contains__(self, eid):
        return eid in self._elements and eid not in self._dirty

    def ids(self):
        with self._lock:
            return [eid for eid in self._elements if eid not in self._dirty]

    # --- reading --------------------------------------------------------------------------------
    def get(self, eid):
        """A copy of the cached element ``eid``, or None."""
        with self._lock:
            entry = self._elements.get(eid)
            if entry is None or eid in self._dirty:
                self.misses += 1
                return None
            if not isinstance(entry, Element):
                entry = utils.msg2element(entry)
                self._elements[eid] = entry
            self.hits += 1
        return clone_element(entry)

    # --- writing --------------------------------------------------------------------------------
    def store(self, elements, snapshot_id):
        """Caches elements (Element objects or WmElement messages) of a server answer at ``snapshot_id``.

        Returns:
            bool: True if taken (the cache was in step with that answer).
        """
        with self._lock:
            if snapshot_id != self.last_snapshot_id:
                return False
            for e in elements:
                if e.id:
                    self._elements[e.id] = e
                    self._dirty.discard(e.id)
            return True

    def invalidate(self, ids):
        """Drops elements changed by this process; they are read from the server until the cache catches up."""
        with self._lock:
            for eid in ids:
                if eid:
                    self._elements.pop(eid, None)
                    self._dirty.add(eid)

    def descendants(self, eid, predicates=None):
        """Ids reachable from ``eid`` over outgoing cached relations (of ``predicates`` if given)."""
        with self._lock:
            found, todo = set(), [eid]
            while todo:
                current = todo.pop()
                entry = self._elements.get(current)
                if entry is None:
                    continue
                for s, p, o in _relation_triples(entry, current):
                    if s == current and o not in found and o != eid and (predicates is None or p in predicates):
                        found.add(o)
                        todo.append(o)
            return found

    def clear(self, forget_snapshot=False):
        """Empties the cache; with ``forget_snapshot`` nothing is taken from the server until the next message."""
        with self._lock:
            self._clear()
            if forget_snapshot:
                self.last_snapshot_id = _NEVER

    def _clear(self):
        self._elements.clear()
        self.clear_count += 1

    # --- monitor --------------------------------------------------------------------------------
    def on_monitor(self, msg):
        """Applies one ``skiros2_msgs/WmMonitor`` message."""
        with self._lock:
            self.message_count += 1
            action = msg.action
            if msg.prev_snapshot_id != self.last_snapshot_id or action == "reset" or \
                    action not in ("add", "update", "remove", "remove_recursive"):
                self._clear()
            self.last_snapshot_id = msg.snapshot_id
            if action in ("add", "update"):
                for m in msg.elements:
                    if not m.id:
                        continue
                    old = self._elements.get(m.id)
                    self._elements[m.id] = m
                    self._reconcile_neighbours(m.id, old, m)
            elif action in ("remove", "remove_recursive"):
                for m in msg.elements:
                    if m.id:
                        self._drop_removed(m, action == "remove_recursive")
            for r in msg.relation:
                self._apply_relation(action, (r.subjectId, r.predicate, r.objectId))

    def _descendants_unlocked(self, eid, first_entry=None):
        found, todo = set(), [eid]
        while todo:
            current = todo.pop()
            entry = self._elements.get(current)
            if entry is None and current == eid:
                entry = first_entry
            if entry is None:
                continue
            for s, _p, o in _relation_triples(entry, current):
                if s == current and o not in found and o != eid:
                    found.add(o)
                    todo.append(o)
        return found

    def _drop_removed(self, m, recursive):
        """Drops a removed element (and, recursive, what it reached) and the neighbours whose relations changed."""
        gone = {m.id}
        if recursive:
            gone |= self._descendants_unlocked(m.id, m)
        neighbours = {end for triple in _relation_triples(m, m.id) for end in (triple[0], triple[2])}
        for eid in gone:
            old = self._elements.pop(eid, None)
            if old is not None:
                neighbours.update(end for triple in _relation_triples(old, eid) for end in (triple[0], triple[2]))
        for end in neighbours - gone:
            self._elements.pop(end, None)

    def _shows(self, end, triple):
        entry = self._elements.get(end)
        return entry is None or triple in _relation_triples(entry, end)

    def _apply_relation(self, action, triple):
        s, _p, o = triple
        for end in (s, o):
            entry = self._elements.get(end)
            if entry is None:
                continue
            present = triple in _relation_triples(entry, end)
            if (action == "add" and present) or (action == "remove" and not present):
                continue
            self._elements.pop(end, None)

    def _reconcile_neighbours(self, eid, old, new):
        """Drops cached neighbours whose copy no longer agrees with the relations of an updated element."""
        new_rels = _relation_triples(new, eid)
        old_rels = _relation_triples(old, eid) if old is not None else set()
        for triple in new_rels - old_rels:
            for end in (triple[0], triple[2]):
                if end != eid and not self._shows(end, triple):
                    self._elements.pop(end, None)
        for triple in old_rels - new_rels:
            for end in (triple[0], triple[2]):
                entry = self._elements.get(end)
                if end != eid and entry is not None and triple in _relation_triples(entry, end):
                    self._elements.pop(end, None)


class MonitorHub:
    """Where a process's monitor messages go: the cache (when enabled), then the clients' callbacks, in order.

    The transport feeds :meth:`on_message` (the ROS interface from its one ``wm/monitor`` subscription, the
    in-process one from the service's publish hook)."""

    def __init__(self):
        self.cache = SceneCache()
        self.cache_enabled = False
        self._callbacks = {}
        self._lock = threading.Lock()

    @property
    def active_cache(self):
        """The cache when any interface of the process keeps one (a change made there invalidates it), else None."""
        return self.cache if self.cache_enabled else None

    def set_callback(self, token, cb):
        """Call ``cb(msg)`` for every message from now on (``cb`` None: stop); ``token`` names the client."""
        with self._lock:
            if cb is None:
                self._callbacks.pop(token, None)
            else:
                self._callbacks[token] = cb

    def on_message(self, msg):
        if self.cache_enabled:
            self.cache.on_monitor(msg)
        with self._lock:
            callbacks = list(self._callbacks.values())
        for cb in callbacks:
            try:
                cb(msg)
            except Exception as e:  # noqa: BLE001 - a client's callback must not stop the others
                log.error("WorldModelInterface", f"monitor callback {cb} failed: {e.__class__.__name__}: {e}")
