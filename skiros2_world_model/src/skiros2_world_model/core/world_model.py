"""The individuals store of the world model: the elements of one context (the scene, or a memory context such
as ``database``), kept as records with indexes and mirrored into rdflib.

:class:`WorldModel` is the public face; each part of the work is its own module:

- :mod:`.scene_index` — the records (a dict ``id -> record``) and the indexes kept current on every change (ids by
  type and by label, relations in both directions and per predicate), from which ``get_element``,
  ``resolve_elements``, ``get_relations`` and ``get_recursive`` answer without scanning the graph or running
  SPARQL, so their cost does not grow with the size of the scene;
- :mod:`.rdf_mirror` — the context written, on every change, into one named graph of the ontology's rdflib
  Dataset, so that SPARQL over the whole graph and saving to Turtle see it;
- :mod:`.element_validation` — the checks of what enters; :mod:`.scene_names` — canonical names and URIs;
- :mod:`.scene_file` — the individuals of a parsed Turtle file as records (``load``);
- :mod:`.scene_records` — the record and its JSON form in journal records; :mod:`.journal_replay` — replaying them;
- :mod:`.id_numbers`, :mod:`.turtle_io`, :mod:`.rdf_terms` — ids, Turtle files, literals.

Every public method holds one lock (the ontology's RLock, shared, so the mirror and SPARQL never race) and either
fully succeeds or raises :class:`WorldModelError` naming what was wrong, leaving the context unchanged. What is
accepted can always be written as Turtle and read back (names are valid IRIs, values pass
:func:`~skiros2_world_model.core.rdf_terms.checked_values`); spatial relations (sub-properties of
``skiros:spatiallyRelated``) never form a cycle; pose values are finite.

Reasoners (:class:`skiros2_common.core.discrete_reasoner.DiscreteReasoner`) see every add/update/remove first
through their ``parse(element, action)``; they get ``init(world_model)`` and may call back from their own thread.

A ``recorder`` (the journal) gets every change twice, inside the lock: ``write(context_id, record)`` before the
change is applied — if it raises, the change is refused and nothing changes — and ``applied(context_id, record)``
after. Change listeners are then called with ``(action, elements, relation, author)``: one call per relation added
or removed (action "add"/"remove", ``relation`` a dict ``{"src", "type", "dst"}``, no elements), then one per
operation (action "add", "update", "remove", "remove_recursive" or "reset", the elements concerned, ``relation``
None).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from typing import Protocol

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, URIRef

import skiros2_common.tools.logger as log
from skiros2_common.core import vocabulary
from skiros2_common.core.property import Property
from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_common.core.world_element import SELF, Element

from .element_validation import POSE_KEYS, ElementValidator
from .errors import WorldModelError
from .id_numbers import IdNumbers
from .journal_replay import replay_record
from .ontology import Ontology
from .rdf_terms import STORABLE, value_of
from .scene_file import read_scene_file, scene_from_graph
from .scene_index import SceneIndex
from .scene_records import SceneRecord, props_json, record_json
from .turtle_io import to_turtle, write_atomically

__all__ = ["POSE_KEYS", "SCENE_ROOT", "ChangeRecorder", "WorldModel", "WorldModelError"]

_TAG = "WorldModel"
_HAS_TEMPLATE = vocabulary.HAS_TEMPLATE
_TEMPLATE = vocabulary.TEMPLATE
_ANY = ("", "Unknown")  # a template type or label that matches anything


class ChangeRecorder(Protocol):
    """What a world model needs from a journal (see the module doc)."""

    def write(self, context_id: str, record: dict) -> None: ...

    def applied(self, context_id: str, record: dict) -> None: ...


class WorldModel:
    """The individuals of one context of the ontology's dataset (the scene by default).

    Args:
        ontology: the :class:`Ontology` holding the classes and properties; its lock is the store's lock.
        context_id: the named graph the individuals are mirrored into.
        label_ids: ids come from labels (``label``, ``label_1``, ...) instead of ``<type>-<n>``, as in the
            original's non-scene contexts; no root element.
    """

    def __init__(self, ontology: Ontology, context_id: str = "scene", label_ids: bool = False):
        self._onto = ontology
        self.lock = ontology.lock
        self.context_id = context_id
        self._label_ids = label_ids
        self._index = SceneIndex(ontology, context_id)
        self._names = self._index.names
        self._mirror = self._index.mirror
        self._ctx = self._mirror.ctx  # the named graph (tests read the mirror through it)
        self._check = ElementValidator(ontology, self._index)
        self._ids = IdNumbers()
        self._reasoners: list = []
        self._listeners: list[Callable] = []
        self.recorder: ChangeRecorder | None = None
        """The journal (see the module doc)."""

    # --- listeners, reasoners ---------------------------------------------------------------------------------

    def add_listener(self, listener: Callable):
        """``listener(action, elements, relation, author)`` is called after every change (see the module doc)."""
        with self.lock:
            self._listeners.append(listener)

    def remove_listener(self, listener: Callable):
        with self.lock:
            if listener in self._listeners:
                self._listeners.remove(listener)

    def add_reasoner(self, reasoner):
        """Host a reasoner: it sees every change through ``parse`` and gets ``init(self)``."""
        with self.lock:
            self._reasoners.append(reasoner)
        reasoner.init(self)

    @property
    def reasoners(self) -> list:
        return list(self._reasoners)

    def get_reasoner(self, name: str):
        """The hosted reasoner whose class is named ``name``. Raises WorldModelError."""
        for r in self._reasoners:
            if r.__class__.__name__ == name:
                return r
        raise WorldModelError(f"no reasoner named {name!r} (loaded: {[r.__class__.__name__ for r in self._reasoners]})")

    def start_reasoners(self):
        """Start every reasoner's background loop (``execute``)."""
        for r in list(self._reasoners):
            r.execute()

    def stop_reasoners(self):
        """Stop every reasoner's background loop (call without holding the lock: the loops may wait for it)."""
        for r in list(self._reasoners):
            r.stop()

    # --- names ----------------------------------------------------------------------------------------------------

    def ontology_changed(self):
        """Forget what was learnt about names and terms (call after the ontology changed)."""
        with self.lock:
            self._names.clear()
            self._check.ontology_changed()

    # --- ids ------------------------------------------------------------------------------------------------------

    def _new_id(self, etype, label, desired, taken):
        """A new id and its number (-1 for label ids); ``taken``: ids of the same request."""
        if self._label_ids:
            eid = IdNumbers.label_id(label, lambda i: i in self._index.records or i in taken or
                                     self._check.is_ontology_individual(i), lambda n: self._names.canon(n, "id"))
            return eid, -1
        numbers = {n for n in taken.values() if n >= 0}
        n = self._ids.new_number(desired, numbers)
        return f"{etype}-{n}", n

    # --- notifications, journal ---------------------------------------------------------------------------------

    def _notify(self, action, elements, relation, author):
        for listener in list(self._listeners):
            try:
                listener(action, elements, relation, author)
            except Exception as e:  # a listener must not break the store
                log.error(_TAG, f"change listener {listener!r} failed on {action}: {type(e).__name__}: {e}")

    def _notify_relations(self, added, removed, author):
        if not self._listeners:
            return
        for s, p, d in removed:
            self._notify("remove", [], {"src": s, "type": p, "dst": d}, author)
        for s, p, d in added:
            self._notify("add", [], {"src": s, "type": p, "dst": d}, author)

    def _journal(self, entry):
        """Hand a change to the journal before it is applied; a journal that cannot keep it refuses the change."""
        if self.recorder is not None:
            try:
                self.recorder.write(self.context_id, entry)
            except Exception as e:
                raise WorldModelError(f"the change could not be journaled ({e}): nothing was changed") from None

    def _journaled(self, entry):
        if self.recorder is not None:
            self.recorder.applied(self.context_id, entry)

    def _parse(self, element, action):
        for r in list(self._reasoners):
            try:
                ok = r.parse(element, action)
            except Exception as e:
                raise WorldModelError(f"reasoner {r.__class__.__name__} failed on {action} of "
                                      f"{element.printState()}: {type(e).__name__}: {e}") from e
            if ok is False:
                raise WorldModelError(f"reasoner {r.__class__.__name__} rejected the {action} of {element.printState()}")

    # --- public API: read ----------------------------------------------------------------------------------------

    def __len__(self):
        return len(self._index.records)

    @property
    def last_id(self) -> int:
        """The highest id number handed out since the last reset or load (-1: none)."""
        return self._ids.last

    def advance_ids(self, number: int):
        """Never hand out ``number`` or a lower one again (a resumed context's highest number)."""
        with self.lock:
            self._ids.advance_to(number)

    @property
    def ontology(self) -> Ontology:
        return self._onto

    def get_sub_properties(self, prop: str) -> list[str]:
        """``prop`` and its sub-properties (reasoners use it)."""
        return self._onto.sub_properties(prop)

    def get_sub_classes(self, cls: str) -> list[str]:
        """``cls`` and its sub-classes."""
        return self._onto.sub_classes(cls)

    def canonical(self, name: str) -> str:
        """The canonical spelling of a name or id (``:Foo`` -> ``skiros:Foo``). Raises WorldModelError."""
        with self.lock:
            return self._names.canon(name)

    def __contains__(self, eid):
        return eid in self._index.records or self._names.names.get(eid) in self._index.records

    def ids(self) -> list[str]:
        """Ids of all elements, in insertion order."""
        with self.lock:
            return list(self._index.records)

    def has_element(self, eid) -> bool:
        with self.lock:
            try:
                return self._names.canon(eid) in self._index.records
            except WorldModelError:
                return False

    def get_element(self, eid: str) -> Element:
        """A copy of the element ``eid`` with its relations. Raises WorldModelError: unknown id."""
        with self.lock:
            return self._index.element(self._index.record(eid))

    def get_elements(self, ids: Iterable[str]) -> list[Element]:
        with self.lock:
            return [self._index.element(self._index.record(i)) for i in ids]

    def get_template_element(self, name: str) -> Element:
        """The template individual ``name`` of the ontology as an Element (label and skiros:Template = name).

        Outgoing object-property triples become relations ``("-1", pred, other)``, incoming ones (except
        skiros:hasTemplate) ``(other, pred, "-1")``. Raises WorldModelError: no such individual.
        """
        with self.lock:
            canon = self._names.canon(name, "template")
            uri = self._names.uri(canon)
            graph = self._onto.graph
            types = [t for t in graph.objects(uri, RDF.type) if t != OWL.NamedIndividual and not isinstance(t, BNode)]
            if not types:
                raise WorldModelError(f"no individual named {name!r} in the ontology")
            light = self._onto.uri2lightstring
            etype = sorted(light(t) for t in types)[0]
            e = Element(etype, canon)
            has_template = self._names.uri(_HAS_TEMPLATE)
            for p, o in sorted(set(graph.predicate_objects(uri)), key=lambda po: (str(po[0]), str(po[1]))):
                if p == RDF.type:
                    continue
                if p == RDFS.label and isinstance(o, Literal):
                    continue
                if isinstance(o, Literal):
                    key, value = light(p), value_of(o)
                    prop = e._properties.get(key)
                    if prop is None:
                        e._properties[key] = Property(key, value)
                    else:
                        prop.addValue(value)
                elif isinstance(o, URIRef) and self._onto.is_object_property(p):
                    e.addRelation(SELF, light(p), light(o))
            for s, p in sorted(set(graph.subject_predicates(uri)), key=lambda sp: (str(sp[0]), str(sp[1]))):
                if p != has_template and isinstance(s, URIRef) and self._onto.is_object_property(p):
                    e.addRelation(light(s), light(p), SELF)
            e._properties[_TEMPLATE] = Property(_TEMPLATE, canon)
            return e

    def get_recursive(self, eid: str, rel_filter: str = "skiros:sceneProperty", type_filter: str = "") -> list[Element]:
        """``eid`` and everything reachable from it over relations in sub-properties of ``rel_filter`` ("" = any)
        to elements whose type is in the sub-classes of ``type_filter`` ("" = any); root first, each once."""
        with self.lock:
            index = self._index
            return [index.element(index.records[i]) for i in self.get_recursive_ids(eid, rel_filter, type_filter)]

    def get_recursive_ids(self, eid: str, rel_filter: str = "skiros:sceneProperty", type_filter: str = "") -> list[str]:
        """The ids :meth:`get_recursive` returns, in the same order (depth first, root first)."""
        with self.lock:
            root = self._index.record(eid).id
            preds = self._sub_properties(rel_filter)
            types = self._sub_classes(type_filter)
            return self._index.preorder(root, None if preds is None else set(preds),
                                        None if types is None else set(types))

    def _sub_properties(self, pred, what="relation filter") -> list | None:
        """``pred`` and its sub-properties (None for the wildcard ""). Raises WorldModelError."""
        if pred in ("", None):
            return None
        canon = self._names.canon(pred, what)
        if not self._onto.is_object_property(canon):
            raise WorldModelError(f"unknown relation predicate {pred!r} (not an object property of the ontology)")
        return self._onto.sub_properties(canon)

    def _sub_classes(self, etype, what="type filter") -> list | None:
        """``etype`` and its sub-classes (None for the wildcards "" and "Unknown"). Raises WorldModelError."""
        if etype in _ANY or etype is None:
            return None
        return self._onto.sub_classes(self._check.check_type(etype, what))

    def resolve_elements(self, template: Element) -> list[Element]:
        """Elements matching the template: type equal or a sub-class ("" or "Unknown": any), label equal
        (unless "" or "Unknown"), and every template property value present ("" or None: the key must exist)."""
        with self.lock:
            index = self._index
            return [index.element(index.records[i]) for i in self.resolve_ids(template)]

    def resolve_ids(self, template: Element) -> list[str]:
        """The ids :meth:`resolve_elements` returns."""
        with self.lock:
            types = self._sub_classes(template.type, "resolve: template type")
            label = template.label if template.label not in _ANY else None
            checks = []
            for prop in template.properties:
                key = self._names.canon(prop.key, "template property")
                checks.append((key, [v for v in prop.values if v not in ("", None)]))
            return self._index.matching(types, label, checks)

    def get_relations(self, src: str = "", pred: str = "", dst: str = "") -> list[dict]:
        """Relations ``{"src", "type", "dst"}`` of the context between ``src`` and ``dst`` whose predicate is a
        sub-property of ``pred``; "" is a wildcard (the matching ids are filled in), "-1" is not."""
        return [{"src": s, "type": p, "dst": d} for s, p, d in self.get_relation_triples(src, pred, dst)]

    def get_relation_triples(self, src: str = "", pred: str = "", dst: str = "") -> list[tuple]:
        """:meth:`get_relations` as ``(src, pred, dst)`` tuples."""
        with self.lock:
            preds = self._sub_properties(pred)
            s = self._names.canon(src, "subject") if src != "" else ""
            d = self._names.canon(dst, "object") if dst != "" else ""
            return self._index.relation_triples(s, preds, d)

    def schema_problems(self, limit: int = 5) -> list[str]:
        """What this context uses that the ontology does not define (any more): types of elements, relation
        predicates, individuals that relations point to. Empty when the context could be saved and loaded again.
        Call after a change of the ontology (it forgets what it learnt about names first)."""
        with self.lock:
            self.ontology_changed()
            problems = []
            for t, ids in list(self._index.by_type.items()):
                try:
                    self._check.check_type(t, "")
                except WorldModelError:
                    problems.append(f"{t} is the type of {len(ids)} element(s), e.g. {next(iter(ids))}")
            for p, pairs in list(self._index.by_pred.items()):
                try:
                    self._check.check_predicate(p, "")
                except WorldModelError:
                    s, d = next(iter(pairs))
                    problems.append(f"{p} is the predicate of {len(pairs)} relation(s), e.g. {s} {p} {d}")
            for d, preds in list(self._index.inc.items()):
                if d not in self._index.records and not self._check.is_ontology_individual(d):
                    p, srcs = next(iter(preds.items()))
                    problems.append(f"{d} is the object of relations, e.g. {next(iter(srcs))} {p} {d}")
            return problems[:limit]

    # --- public API: modify --------------------------------------------------------------------------------------

    def add_element(self, e: Element, author: str = "") -> Element:
        """Add an element; its id becomes ``<type>-<n>`` (its own number if free, else the one after the highest
        handed out) and is written into ``e``. Relations with "-1" at one end are the element's; the other end
        must exist. Returns the stored element (a copy). Raises WorldModelError."""
        return self.add_elements([e], author)[0]

    def add_elements(self, elements: Iterable[Element], author: str = "") -> list[Element]:
        """Add several elements, all or none (see :meth:`add_element`)."""
        with self.lock:
            index, check = self._index, self._check
            elements = list(elements)
            prepared, taken, old_ids = [], {}, []
            try:
                for e in elements:
                    if not isinstance(e, Element):
                        raise WorldModelError(f"add: {e!r} is not an Element")
                    where = f"add {e.printState()}"
                    etype = check.check_type(e.type, where)
                    label = check.label(e, where)
                    desired = -1 if self._label_ids else e.getIdNumber()
                    eid, number = self._new_id(etype, label, desired, taken)
                    taken[eid] = number
                    old_ids.append((e, e.id))
                    self_ids = {SELF, eid} | ({e.id} if e.id else set())
                    e._id = eid
                    self._parse(e, "add")
                    where = f"add {e.printState()}"
                    etype = check.check_type(e.type, where)
                    label = check.label(e, where)
                    props = check.make_props(e, where)
                    rels = check.make_relations(e, eid, self_ids, where, taken)
                    rec = SceneRecord(eid, etype, label, props)
                    if props.get(_TEMPLATE) and props[_TEMPLATE].values:
                        target = self._names.safe_canon(props[_TEMPLATE].values[0])
                        if target and check.is_ontology_individual(target):
                            rels.append((eid, self._names.canon(_HAS_TEMPLATE), target))
                    prepared.append((rec, rels))
                check.check_acyclic([r for _, rels in prepared for r in rels], "add")
                entries = [{"op": "add", "e": record_json(rec, rels)} for rec, rels in prepared]
                for entry in entries:
                    self._journal(entry)
            except Exception:
                for e, old in old_ids:
                    e._id = old
                raise
            added_rels = []
            for rec, _rels in prepared:
                rec.triples = self._mirror.triples(rec.id, rec.type, rec.label, rec.props)
                index.add(rec)
                if taken[rec.id] >= 0:
                    self._ids.commit(taken[rec.id])
            for _rec, rels in prepared:
                for r in rels:
                    if index.link(*r):
                        added_rels.append(r)
            result = [index.element(rec) for rec, _ in prepared]
            for entry in entries:
                self._journaled(entry)
            self._notify_relations(added_rels, (), author)
            self._notify("add", result, None, author)
            return result

    def update_element(self, e: Element, author: str = "") -> Element:
        """Replace an element's type, label, properties and relations (both directions) with those of ``e``.
        Returns the stored element. Raises WorldModelError: unknown id, type, predicate or relation end."""
        return self.update_elements([e], author)[0]

    def update_elements(self, elements: Iterable[Element], author: str = "") -> list[Element]:
        """Update several elements, all or none (see :meth:`update_element`)."""
        with self.lock:
            index, check = self._index, self._check
            prepared = []
            for e in elements:
                where = f"update {e.printState()}"
                rec = index.record(e.id, f"{where}: ")
                self._parse(e, "update")
                etype = check.check_type(e.type, where)
                label = check.label(e, where)
                props = check.make_props(e, where)
                rels = check.make_relations(e, rec.id, {SELF, rec.id, e.id}, where)
                prepared.append((SceneRecord(rec.id, etype, label, props), rels))
            removed_now = [r for new, rels in prepared for r in index.relations_of(new.id) if r not in set(rels)]
            check.check_acyclic([r for _, rels in prepared for r in rels], "update", removed_now)
            entries = [{"op": "update", "e": record_json(new, rels)} for new, rels in prepared]
            for entry in entries:
                self._journal(entry)
            added, removed, stored = [], [], []
            for new, rels in prepared:
                old = index.records[new.id]
                new.triples = self._mirror.triples(new.id, new.type, new.label, new.props)
                index.replace(old, new)
                wanted = dict.fromkeys(rels)
                for r in index.relations_of(new.id):
                    if r not in wanted and index.unlink(*r):
                        removed.append(r)
                for r in wanted:
                    if index.link(*r):
                        added.append(r)
                stored.append(new)
            result = [index.element(rec) for rec in stored]
            for entry in entries:
                self._journaled(entry)
            self._notify_relations(added, removed, author)
            self._notify("update", result, None, author)
            return result

    def update_properties(self, e: Element, author: str = "", reasoner=None) -> Element:
        """Replace an element's label and properties (relations and type untouched).

        With ``reasoner`` (a hosted reasoner or its class name) only the properties that reasoner owns
        (``getAssociatedProperties`` and ``getAssociatedData``) are written; the others stay.
        Returns the stored element. Raises WorldModelError."""
        return self.update_properties_many([e], author, reasoner)[0]

    def update_properties_many(self, elements: Iterable[Element], author: str = "", reasoner=None) -> list[Element]:
        """:meth:`update_properties` for several elements, all or none."""
        with self.lock:
            index, check = self._index, self._check
            keys = None
            if reasoner not in (None, ""):
                r = self.get_reasoner(reasoner) if isinstance(reasoner, str) else reasoner
                keys = set()
                for k in list(r.getAssociatedProperties()) + list(r.getAssociatedData()):
                    canon = self._names.safe_canon(k) if isinstance(k, str) and not k.startswith(":") else None
                    if canon:
                        keys.add(canon)
            prepared = []
            for e in elements:
                where = f"update_properties {e.printState()}"
                rec = index.record(e.id, f"{where}: ")
                self._parse(e, "update")
                label = check.label(e, where)
                props = check.make_props(e, where)
                if keys is not None:
                    merged = {k: p for k, p in rec.props.items() if k not in keys}
                    merged.update((k, p) for k, p in props.items() if k in keys)
                    props = merged
                    label = rec.label
                prepared.append(SceneRecord(rec.id, rec.type, label, props))
            entries = [{"op": "props", "id": new.id, "label": new.label, "p": props_json(new.props)}
                       for new in prepared]
            for entry in entries:
                self._journal(entry)
            for new in prepared:
                old = index.records[new.id]
                new.triples = self._mirror.triples(new.id, new.type, new.label, new.props)
                index.replace(old, new)
            result = [index.element(rec) for rec in prepared]
            for entry in entries:
                self._journaled(entry)
            self._notify("update", result, None, author)
            return result

    def remove_element(self, eid, author: str = "") -> Element:
        """Remove an element (an id or an Element) and every relation to or from it. Returns it as it was."""
        return self.remove_elements([eid], author)[0]

    def remove_elements(self, ids: Iterable, author: str = "", action: str = "remove") -> list[Element]:
        """Remove several elements, all or none (see :meth:`remove_element`)."""
        with self.lock:
            recs = {}
            for x in ids:
                eid = x.id if isinstance(x, Element) else x
                rec = self._index.record(eid, "remove: ")
                recs[rec.id] = rec
            return self._remove(list(recs.values()), author, action, None)

    def _remove(self, recs, author, action, announced):
        index = self._index
        if not self._label_ids and any(rec.id == SCENE_ROOT for rec in recs):
            raise WorldModelError(f"{action}: the scene root {SCENE_ROOT} cannot be removed (reset or load the scene "
                                  "instead)")
        elements = [index.element(rec) for rec in recs]
        for e in elements:
            self._parse(e, "remove")
        entry = {"op": "remove", "ids": [rec.id for rec in recs]}
        self._journal(entry)
        removed = []
        for rec in recs:
            for r in index.relations_of(rec.id):
                if index.unlink(*r, mirror=r[0] != rec.id):
                    removed.append(r)
            index.remove(rec)
            self._ids.release(rec.id)
        self._journaled(entry)
        self._notify_relations((), removed, author)
        self._notify(action, announced if announced is not None else elements, None, author)
        return elements

    def remove_recursive(self, eid, author: str = "", rel_filter: str = "skiros:sceneProperty",
                         type_filter: str = "") -> list[Element]:
        """Remove an element and everything :meth:`get_recursive` reaches from it. Returns the removed elements.
        The listeners get action "remove_recursive" with the requested element only."""
        return self.remove_recursive_many([eid], author, rel_filter, type_filter)

    def remove_recursive_many(self, ids: Iterable, author: str = "", rel_filter: str = "skiros:sceneProperty",
                              type_filter: str = "") -> list[Element]:
        with self.lock:
            index = self._index
            order, requested = {}, []
            for x in ids:
                eid = x.id if isinstance(x, Element) else x
                rec = index.record(eid, "remove_recursive: ")
                requested.append(index.element(rec))
                for i in self.get_recursive_ids(rec.id, rel_filter, type_filter):
                    order[i] = None
            recs = [index.records[i] for i in order]
            return self._remove(recs, author, "remove_recursive", requested)

    def set_relation(self, src: str, pred: str, dst: str, value: bool = True, author: str = "") -> bool:
        """Add (value True) or remove a relation between two elements. Returns whether the context changed.
        Raises WorldModelError: unknown element or predicate, or a spatial relation that would make a cycle."""
        with self.lock:
            index, check = self._index, self._check
            where = f"set_relation {src}-{pred}-{dst}"
            p = check.check_predicate(pred, where)
            s = index.record(src, f"{where}: ").id
            d = self._names.canon(dst, f"{where}: object")
            if d not in index.records and not check.is_ontology_individual(d):
                raise WorldModelError(f"{where}: unknown element id {dst!r} (not in the context {self.context_id!r})")
            exists = index.has_relation(s, p, d)
            if exists == bool(value):
                return False
            if value:
                check.check_acyclic([(s, p, d)], where)
            entry = {"op": "rel", "r": [s, p, d], "v": bool(value)}
            self._journal(entry)
            if value:
                index.link(s, p, d)
            else:
                index.unlink(s, p, d)
            self._journaled(entry)
            self._notify("add" if value else "remove", [], {"src": s, "type": p, "dst": d}, author)
            return True

    # --- reset, load, save ---------------------------------------------------------------------------------------

    def _clear(self):
        self._index.clear()
        self._ids.clear()

    def reset(self, scene_template: str | None = "skiros:blank_scene", author: str = ""):
        """Empty the context; the scene gets its root ``skiros:Scene-0`` from the template individual (else a
        bare ``Element("skiros:Scene")``). ``scene_template=None`` or a context with label ids: no root."""
        with self.lock:
            root = None
            if scene_template is not None and not self._label_ids:
                try:
                    root = self.get_template_element(scene_template)
                except WorldModelError as e:
                    log.warn(_TAG, f"{e}; the scene root is a bare skiros:Scene")
                    root = Element("skiros:Scene", scene_template)
                root._relations = []
                root._id = SCENE_ROOT
                self._parse(root, "add")
                props = self._check.make_props(root, "reset")
                rec = SceneRecord(SCENE_ROOT, self._check.check_type(root.type, "reset"), root.label, props)
            entry = {"op": "reset", "template": scene_template}
            self._journal(entry)
            self._clear()
            if root is not None:
                rec.triples = self._mirror.triples(rec.id, rec.type, rec.label, rec.props)
                self._index.add(rec)
                self._ids.use(rec.id)
                template = self._names.safe_canon(scene_template)
                if template and self._check.is_ontology_individual(template):
                    self._index.link(rec.id, self._names.canon(_HAS_TEMPLATE), template)
            self._journaled(entry)
            self._notify("reset", [], None, author)

    def read_file(self, path) -> Graph:
        """Parse a Turtle file (no lock needed). Raises WorldModelError naming the file and line of a syntax
        error."""
        return read_scene_file(path)

    def load(self, path=None, author: str = "", empty_properties: dict | None = None, graph: Graph | None = None,
             where: str | None = None):
        """Replace the context with the individuals of a Turtle file (no root is added). A syntax error, an
        unknown type or predicate, a spatial cycle, or (in the scene) a file without ``skiros:Scene-0`` raises
        WorldModelError naming the file (and line) and leaves the context unchanged.

        ``empty_properties`` ({id: {key: type name}}) restores properties without values (journal snapshots);
        ``graph``: the file already parsed with :meth:`read_file` (which needs no lock); ``where``: the name used
        in errors (default the path). Returns the element count."""
        where = where or os.fspath(path)
        if graph is None:
            graph = self.read_file(path)
        # the records are made from the parsed file without holding the lock for long (each ontology check
        # takes it); only the swap below holds it
        records, relations = scene_from_graph(graph, where, self._check, not self._label_ids, empty_properties)
        with self.lock:
            for rec in records:
                rec.triples = self._mirror.triples(rec.id, rec.type, rec.label, rec.props)
            entry = {"op": "load", "path": os.path.abspath(os.fspath(path)) if path is not None else where}
            self._journal(entry)
            self._clear()
            for rec in records:
                self._index.add(rec)
                self._ids.use(rec.id)
            for r in relations:
                self._index.link(*r)
            self._journaled(entry)
            self._notify("reset", [], None, author)
            return len(records)

    def capture(self):
        """A consistent copy of the context to write out without holding the lock (cheap: stored records are
        never changed, only replaced; the relation index is copied)."""
        with self.lock:
            return (list(self._index.records.values()),
                    {s: {p: list(d) for p, d in preds.items()} for s, preds in self._index.out.items()},
                    self._onto.namespaces())

    def to_turtle(self, header: str = "", state=None) -> str:
        """The context (or a :meth:`capture` of it) as Turtle text (one block per individual, with its
        outgoing relations). Only :meth:`capture` holds the lock."""
        records, out, namespaces = state if state is not None else self.capture()
        return to_turtle(records, out, namespaces, lambda canon: str(self._names.uri(canon)), header)

    def save(self, path, header: str = "", fsync: bool = True):
        """Write the context to a Turtle file (atomically: a temporary file renamed over it; folders created)."""
        write_atomically(path, self.to_turtle(header), fsync)

    def empty_properties(self, state=None) -> dict:
        """{id: {key: type name}} of the properties without values (Turtle has no triple for them), of the
        context or of a :meth:`capture` of it."""
        records = state[0] if state is not None else self.capture()[0]
        result = {}
        for rec in records:
            empty = {k: STORABLE[p.dataType()] for k, p in rec.props.items() if not p.values}
            if empty:
                result[rec.id] = empty
        return result

    # --- journal replay ------------------------------------------------------------------------------------------

    def apply_record(self, entry: dict) -> list[str]:
        """Re-apply a change record (as given to the recorder) without reasoners, listeners or recording.

        Returns what of it could not be applied (relations to elements that do not exist: their other end was
        lost). Raises WorldModelError: a record that cannot be applied at all."""
        with self.lock:
            saved = self.recorder, self._listeners, self._reasoners
            self.recorder, self._listeners, self._reasoners = None, [], []
            try:
                return replay_record(entry, self._index, self._check, self._ids, self.reset, self.load)
            finally:
                self.recorder, self._listeners, self._reasoners = saved
