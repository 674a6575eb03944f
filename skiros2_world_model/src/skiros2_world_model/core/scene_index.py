"""The indexed store of a world-model context: its records, the indexes over them, and the queries they answer.

The master copy of each individual is a :class:`~skiros2_world_model.core.scene_records.SceneRecord` in a dict
``id -> record``; indexes are kept current on every change: ids by exact type, ids by label, outgoing and
incoming relations per id (predicate -> ids, in insertion order) and relation pairs per predicate. Looking up an
element, resolving a template, listing relations and walking the relations below an element answer from them and
never scan the graph or run SPARQL, so their cost does not grow with the size of the context.

Every change of the index is written into the context's RDF mirror in the same step (only what changed). The
index checks nothing: its callers validate first (``element_validation``) and hold the ontology's lock.
"""

from __future__ import annotations

from skiros2_common.core.world_element import SELF, Element

from .errors import WorldModelError
from .ontology import Ontology
from .rdf_mirror import SceneMirror
from .scene_names import SceneNames
from .scene_records import SceneRecord, copy_property

__all__ = ["SceneIndex"]


class SceneIndex:
    """The records of one context with their indexes, names and mirror (not thread-safe: the caller locks).

    Args:
        ontology: the ontology whose dataset holds the mirror.
        context_id: the named graph of the mirror (also named in errors).
    """

    def __init__(self, ontology: Ontology, context_id: str):
        self.context_id = context_id
        self.records: dict[str, SceneRecord] = {}
        self.by_type: dict[str, dict] = {}  # type -> {id: None}
        self.by_label: dict[str, dict] = {}  # label -> {id: None}
        self.out: dict[str, dict[str, dict]] = {}  # src -> pred -> {dst: None}
        self.inc: dict[str, dict[str, dict]] = {}  # dst -> pred -> {src: None}
        self.by_pred: dict[str, dict] = {}  # pred -> {(src, dst): None}
        self.names = SceneNames(ontology, self.records)
        self.mirror = SceneMirror(ontology, context_id, self.names)

    # --- look-up ----------------------------------------------------------------------------------------------

    def record(self, eid, where="") -> SceneRecord:
        """The record of an id (any spelling). Raises WorldModelError: not a name, or no such element."""
        canon = self.names.names.get(eid) if isinstance(eid, str) else None
        if canon is None:
            canon = self.names.canon(eid, f"{where}id" if where else "id")
        rec = self.records.get(canon)
        if rec is None:
            raise WorldModelError(f"{where}unknown element id {eid!r} (not in the context {self.context_id!r})")
        return rec

    def element(self, rec: SceneRecord) -> Element:
        """A new Element (a copy) of a record, with its relations ("-1" for itself)."""
        e = Element(rec.type, rec.label, rec.id)
        e._properties = {k: copy_property(p) for k, p in rec.props.items()}
        rels = e._relations
        out = self.out.get(rec.id)
        if out:
            for pred, dsts in out.items():
                for d in dsts:
                    rels.append({"src": SELF, "type": pred, "dst": d, "state": True, "abstract": False})
        inc = self.inc.get(rec.id)
        if inc:
            for pred, srcs in inc.items():
                for s in srcs:
                    if s != rec.id:  # a self loop is listed once, as outgoing
                        rels.append({"src": s, "type": pred, "dst": SELF, "state": True, "abstract": False})
        return e

    def relations_of(self, eid) -> list:
        """Every (src, pred, dst) with ``eid`` at one end."""
        rels = [(eid, p, d) for p, dsts in self.out.get(eid, {}).items() for d in dsts]
        rels += [(s, p, eid) for p, srcs in self.inc.get(eid, {}).items() for s in srcs if s != eid]
        return rels

    def has_relation(self, s, p, d) -> bool:
        """Whether the relation ``(s, p, d)`` is stored."""
        return d in self.out.get(s, {}).get(p, ())

    # --- queries ----------------------------------------------------------------------------------------------

    def preorder(self, root, preds: set | None, types: set | None) -> list[str]:
        """``root`` and the ids reached from it over relations in ``preds`` (None: any) to elements of a type in
        ``types`` (None: any), depth first, root first, each once."""
        records = self.records
        order, seen = [], {root}
        stack = [root]
        while stack:
            current = stack.pop()
            order.append(current)
            children = []
            for pred, dsts in self.out.get(current, {}).items():
                if preds is not None and pred not in preds:
                    continue
                for d in dsts:
                    if d not in seen and d in records and (types is None or records[d].type in types):
                        seen.add(d)
                        children.append(d)
            stack.extend(reversed(children))
        return order

    def matching(self, types: list | None, label: str | None, checks: list) -> list[str]:
        """Ids of the elements whose type is in ``types`` (None: any) and label is ``label`` (None: any) that have
        every ``(key, values)`` of ``checks`` (the key, holding each of the values)."""
        records = self.records
        if label is not None:
            candidates = list(self.by_label.get(label, ()))
            if types is not None:
                wanted = set(types)
                candidates = [i for i in candidates if records[i].type in wanted]
        elif types is not None:
            candidates = [i for t in types for i in self.by_type.get(t, ())]
        else:
            candidates = list(records)
        if not checks:
            return candidates
        result = []
        for i in candidates:
            props = records[i].props
            for key, values in checks:
                have = props.get(key)
                if have is None or any(have.find(v) < 0 for v in values):
                    break
            else:
                result.append(i)
        return result

    def relation_triples(self, s: str, preds: list | None, d: str) -> list[tuple]:
        """Relations ``(src, pred, dst)`` from ``s`` to ``d`` ("" = any) whose predicate is in ``preds`` (None:
        any; the order of ``preds`` is the order of the answer when both ends are any)."""
        result = []
        pred_set = None if preds is None else set(preds)
        if s:
            for p, dsts in self.out.get(s, {}).items():
                if pred_set is None or p in pred_set:
                    if d:
                        if d in dsts:
                            result.append((s, p, d))
                    else:
                        result.extend((s, p, x) for x in dsts)
        elif d:
            for p, srcs in self.inc.get(d, {}).items():
                if pred_set is None or p in pred_set:
                    result.extend((x, p, d) for x in srcs)
        else:
            for p in (preds if preds is not None else list(self.by_pred)):
                result.extend((a, p, b) for a, b in self.by_pred.get(p, ()))
        return result

    # --- changes ----------------------------------------------------------------------------------------------

    def add(self, rec: SceneRecord):
        """Store a new record (its triples made) and write its triples."""
        self.records[rec.id] = rec
        self.names.remember(rec.id, rec.id)
        self.by_type.setdefault(rec.type, {})[rec.id] = None
        self.by_label.setdefault(rec.label, {})[rec.id] = None
        self.mirror.add(rec.triples)

    def remove(self, rec: SceneRecord):
        """Forget a record whose relations are already unlinked (outgoing ones without their mirror triples)."""
        del self.records[rec.id]
        _discard(self.by_type, rec.type, rec.id)
        _discard(self.by_label, rec.label, rec.id)
        self.mirror.remove_subject(rec.id)  # data and outgoing relation triples
        self.names.forget(rec.id)

    def replace(self, old: SceneRecord, new: SceneRecord):
        """Swap the record of an id, writing only the changed mirror triples."""
        if old.type != new.type:
            _discard(self.by_type, old.type, old.id)
            self.by_type.setdefault(new.type, {})[new.id] = None
        if old.label != new.label:
            _discard(self.by_label, old.label, old.id)
            self.by_label.setdefault(new.label, {})[new.id] = None
        self.records[new.id] = new
        self.mirror.replace(old.triples, new.triples)

    def link(self, s, p, d) -> bool:
        """Add a relation; returns whether it is new."""
        out = self.out.setdefault(s, {}).setdefault(p, {})
        if d in out:
            return False
        out[d] = None
        self.inc.setdefault(d, {}).setdefault(p, {})[s] = None
        self.by_pred.setdefault(p, {})[(s, d)] = None
        self.mirror.add_relation(s, p, d)
        return True

    def unlink(self, s, p, d, mirror=True) -> bool:
        """Remove a relation (``mirror`` False: its triple is removed with its subject); returns whether it was
        there."""
        out = self.out.get(s, {}).get(p)
        if out is None or d not in out:
            return False
        del out[d]
        if not out:
            del self.out[s][p]
            if not self.out[s]:
                del self.out[s]
        inc = self.inc[d][p]
        del inc[s]
        if not inc:
            del self.inc[d][p]
            if not self.inc[d]:
                del self.inc[d]
        pairs = self.by_pred[p]
        del pairs[(s, d)]
        if not pairs:
            del self.by_pred[p]
        if mirror:
            self.mirror.remove_relation(s, p, d)
        return True

    def clear(self):
        """Forget every record, relation and name, and empty the mirror."""
        ids = list(self.records)
        self.records.clear()
        self.by_type.clear()
        self.by_label.clear()
        self.out.clear()
        self.inc.clear()
        self.by_pred.clear()
        self.names.clear()
        self.mirror.clear(ids)


def _discard(index, key, eid):
    ids = index.get(key)
    if ids is not None:
        ids.pop(eid, None)
        if not ids:
            del index[key]
