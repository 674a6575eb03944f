"""The individuals store of the world model: the elements of one context (the scene, or a memory context such
as ``database``), kept as Elements with indexes and mirrored into rdflib.

The master copy of each individual is a record in a dict ``id -> record``; indexes are kept current on every
change: ids by exact type, ids by label, outgoing and incoming relations per id (predicate -> ids) and relation
pairs per predicate. ``get_element``, ``resolve_elements``, ``get_relations`` and ``get_recursive`` answer from
them and never scan the graph or run SPARQL, so their cost does not grow with the size of the scene.

The context is also written, on every change, into one named graph of the ontology's rdflib Dataset (the mirror),
so that SPARQL over the whole graph and saving to Turtle see it. The triple mapping (reference §4.3):

- ``(id rdf:type owl:NamedIndividual)``, ``(id rdf:type <type>)``, ``(id rdfs:label "<label>")``;
- one literal per property value (multi-valued properties keep all their values): str ``xsd:string``, float
  ``xsd:double``, int ``xsd:integer``, bool ``xsd:boolean``, dict and list ``rdf:JSON`` (JSON text);
- one triple per relation ``(src pred dst)``.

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

import copy
import math
import os
from collections.abc import Callable, Iterable
from typing import Protocol

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, URIRef

import skiros2_common.tools.logger as log
from skiros2_common.core import vocabulary
from skiros2_common.core.property import Property
from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_common.core.world_element import SELF, Element

from .errors import WorldModelError
from .id_numbers import IdNumbers
from .ontology import Ontology, OntologyError
from .rdf_terms import STORABLE, TYPE_BY_NAME, LiteralCache, checked_values, value_of
from .turtle_io import TurtleError, parse_turtle, to_turtle, write_atomically

__all__ = ["POSE_KEYS", "SCENE_ROOT", "ChangeRecorder", "WorldModel", "WorldModelError"]

_TAG = "WorldModel"
POSE_KEYS = frozenset(vocabulary.POSE_KEYS)
"""Properties whose values must be finite numbers (a NaN pose breaks tf and every geometric reasoner)."""
_HAS_TEMPLATE = vocabulary.HAS_TEMPLATE
_TEMPLATE = vocabulary.TEMPLATE
_SPATIAL = vocabulary.SPATIALLY_RELATED
_ANY = ("", "Unknown")  # a template type or label that matches anything
_NAME_CACHE_SIZE = 20_000


class ChangeRecorder(Protocol):
    """What a world model needs from a journal (see the module doc)."""

    def write(self, context_id: str, record: dict) -> None: ...

    def applied(self, context_id: str, record: dict) -> None: ...


class _Record:
    """The master copy of one individual (relations live in the indexes)."""

    __slots__ = ("id", "type", "label", "props", "triples")

    def __init__(self, eid, etype, label, props, triples=()):
        self.id = eid
        self.type = etype
        self.label = label
        self.props = props  # {canonical key: Property}, never mutated once stored (copy on write)
        self.triples = triples  # mirror triples of type, label and property values


def _copy_property(prop):
    new = Property.__new__(Property)
    new.__dict__.update(prop.__dict__)
    if prop._data_type is dict or prop._data_type is list:  # containers are copied too: no sharing with the store
        new._values = copy.deepcopy(prop._values)
    else:
        new._values = list(prop._values)
    return new


def _stored_property(key, dtype, values):
    prop = Property(key, dtype)
    prop._values = values
    return prop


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
        with self.lock:
            self._ctx = ontology.graph.graph(URIRef(context_id))
        self._store = ontology.graph.store
        self._records: dict[str, _Record] = {}
        self._by_type: dict[str, dict] = {}
        self._by_label: dict[str, dict] = {}
        self._out: dict[str, dict[str, dict]] = {}
        self._in: dict[str, dict[str, dict]] = {}
        self._by_pred: dict[str, dict] = {}
        self._ids = IdNumbers()
        self._names: dict = {}  # spelling -> canonical lightstring, only for names known to be in use (bounded)
        self._uris: dict = {}  # canonical lightstring -> URIRef, same rule
        self._known_classes: set = set()
        self._known_preds: set = set()
        self._spatial: frozenset | None = None
        self._literals = LiteralCache()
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

    def _canon(self, name, what="name") -> str:
        """The canonical lightstring of a name (``Foo`` and ``:Foo`` -> ``skiros:Foo``). Raises WorldModelError:
        not a name, an unknown prefix, or not a valid IRI."""
        canon = self._names.get(name)
        if canon is not None:
            return canon
        if not isinstance(name, str) or not name.strip():
            raise WorldModelError(f"{what} {name!r} is not a name")
        if name == SELF:
            return SELF
        try:
            uri = self._onto.lightstring2uri(name)
        except OntologyError as e:
            raise WorldModelError(f"{what} {name!r}: {e}") from None
        return self._onto.uri2lightstring(uri)

    def _remember(self, name, canon):
        """Cache the spelling of a name in use (an id, a type, a predicate or a property key)."""
        if len(self._names) >= _NAME_CACHE_SIZE:
            self._names.clear()
            self._uris = {r: self._uris[r] for r in self._records if r in self._uris}
        self._names[name] = canon
        self._names[canon] = canon

    def _uri(self, canon) -> URIRef:
        uri = self._uris.get(canon)
        if uri is None:
            uri = self._onto.lightstring2uri(canon)
            if canon in self._names:  # cached for names in use only
                self._uris[canon] = uri
        return uri

    def _known_uri(self, canon) -> URIRef:
        """The URIRef of a name that is in use: cached."""
        uri = self._uris.get(canon)
        if uri is None:
            uri = self._uris[canon] = self._onto.lightstring2uri(canon)
        return uri

    def ontology_changed(self):
        """Forget what was learnt about names and terms (call after the ontology changed)."""
        with self.lock:
            self._names.clear()
            self._uris.clear()
            self._known_classes.clear()
            self._known_preds.clear()
            self._spatial = None

    def _check_type(self, etype, where) -> str:
        canon = self._canon(etype, f"{where}: type")
        if canon in self._known_classes:
            return canon
        onto = self._onto
        with self.lock:
            uri = self._uri(canon)
            known = (canon in ("owl:Thing", "rdfs:Resource") or len(onto.super_classes(canon)) > 1
                     or len(onto.sub_classes(canon)) > 1 or (uri, RDF.type, OWL.Class) in onto.graph
                     or (uri, RDF.type, RDFS.Class) in onto.graph
                     or (uri, RDF.type, URIRef(str(OWL) + "class")) in onto.graph)
        if not known:
            raise WorldModelError(f"{where}: unknown type {etype!r} (not a class of the ontology)")
        self._known_classes.add(canon)
        self._remember(etype, canon)
        return canon

    def _check_predicate(self, pred, where) -> str:
        canon = self._canon(pred, f"{where}: predicate")
        if canon in self._known_preds:
            return canon
        if not self._onto.is_object_property(canon):
            if self._onto.is_datatype_property(canon):
                raise WorldModelError(f"{where}: {pred!r} is a datatype property, not a relation")
            raise WorldModelError(f"{where}: unknown relation predicate {pred!r} (not an object property of the "
                                  "ontology)")
        self._known_preds.add(canon)
        self._remember(pred, canon)
        return canon

    def _is_ontology_individual(self, canon) -> bool:
        """Whether ``canon`` is an individual of the dataset outside this context (a template, another context's
        element)."""
        with self.lock:
            if canon in self._records:
                return False
            try:
                uri = self._uri(canon)
            except OntologyError:
                return False
            return any(True for _ in self._onto.graph.triples((uri, RDF.type, None)))

    def _spatial_preds(self) -> frozenset:
        if self._spatial is None:
            try:
                self._spatial = frozenset(self._onto.sub_properties(_SPATIAL))
            except OntologyError:
                self._spatial = frozenset()
        return self._spatial

    # --- element <-> record -------------------------------------------------------------------------------------

    @staticmethod
    def _label(element, where) -> str:
        label = element.label if isinstance(element.label, str) else str(element.label)
        try:
            checked_values([label], str)
        except ValueError as e:
            raise WorldModelError(f"{where}: label: {e}") from None
        return label

    def _make_props(self, element, where) -> dict:
        props = {}
        for prop in element.properties:
            key = self._canon(prop.key, f"{where}: property")
            self._remember(prop.key, key)
            dtype = prop.dataType()
            if dtype is tuple:
                dtype = list
            if dtype not in STORABLE:
                raise WorldModelError(f"{where}: property {prop.key!r} holds {getattr(dtype, '__name__', dtype)} "
                                      "values, which cannot be stored (use str, float, int, bool, dict or list)")
            try:
                values = checked_values(prop.values, dtype)
            except (TypeError, ValueError) as e:
                raise WorldModelError(f"{where}: property {prop.key!r}: values cannot be stored: {e}") from None
            if key in POSE_KEYS and any(isinstance(v, (int, float)) and not math.isfinite(v) for v in values):
                raise WorldModelError(f"{where}: property {prop.key!r} = {values!r}: a pose must be finite "
                                      "(NaN and infinity are refused)")
            if key in props and props[key].values:
                raise WorldModelError(f"{where}: property {prop.key!r} given twice (as {key})")
            props[key] = _stored_property(key, dtype, values)
        return props

    def _make_triples(self, eid, etype, label, props) -> tuple:
        s = self._known_uri(eid)
        triples = [(s, RDF.type, OWL.NamedIndividual), (s, RDF.type, self._known_uri(etype)),
                   (s, RDFS.label, Literal(label))]
        literal = self._literals.literal
        for key, prop in props.items():
            p = self._known_uri(key)
            dtype = prop.dataType()
            for v in prop.values:
                triples.append((s, p, literal(v, dtype)))
        return tuple(dict.fromkeys(triples))

    def _make_relations(self, element, eid, self_ids, where, pending=()) -> list:
        """The element's relations as (src, pred, dst) with ids; the other end must exist."""
        rels = []
        for r in element.getRelations():
            if not r.get("state", True):
                continue
            src, pred, dst = r.get("src"), r.get("type"), r.get("dst")
            if isinstance(src, Element) or isinstance(dst, Element):
                raise WorldModelError(f"{where}: relation {r.get('type')!r} to an element not in the world model")
            text = f"{src}-{pred}-{dst}"
            p = self._check_predicate(pred, f"{where}: relation {text}")
            s = SELF if src in self_ids else self._canon(src, f"{where}: relation {text}: subject")
            d = SELF if dst in self_ids else self._canon(dst, f"{where}: relation {text}: object")
            if s == SELF and d == SELF:
                rels.append((eid, p, eid))
            elif s == SELF:
                if d not in self._records and d not in pending and not self._is_ontology_individual(d):
                    raise WorldModelError(f"{where}: relation {text}: unknown object {dst!r} (no such element)")
                rels.append((eid, p, d))
            elif d == SELF:
                if s not in self._records and s not in pending:
                    raise WorldModelError(f"{where}: relation {text}: unknown subject {src!r} (no such element)")
                rels.append((s, p, eid))
            else:
                raise WorldModelError(f"{where}: relation {text} does not involve the element (use \"-1\" for it)")
        return list(dict.fromkeys(rels))

    def _check_acyclic(self, rels, where, removed=()):
        """Refuse spatial relations that would make an element contain itself, directly or through others.

        ``rels`` are the relations to add (some may exist already), ``removed`` those that go away in the same
        change."""
        spatial = self._spatial_preds()
        new = [(s, d) for s, p, d in rels if p in spatial]
        if not new:
            return
        extra: dict = {}
        for s, d in new:
            extra.setdefault(s, set()).add(d)
        gone = {(s, d) for s, p, d in removed if p in spatial}
        for s, d in new:
            if s == d:
                raise WorldModelError(f"{where}: {s} cannot be spatially related to itself")
            seen, stack = {d}, [d]
            while stack:  # does s already hang below d?
                current = stack.pop()
                children = set(extra.get(current, ()))
                for p, dsts in self._out.get(current, {}).items():
                    if p in spatial:
                        children.update(x for x in dsts if (current, x) not in gone)
                if s in children:
                    raise WorldModelError(f"{where}: relation {s} -> {d} would make a cycle of spatial relations "
                                          f"({d} already holds {s}, directly or through other elements)")
                for c in children:
                    if c not in seen:
                        seen.add(c)
                        stack.append(c)

    def _element(self, rec: _Record) -> Element:
        """A new Element (a copy) of a record, with its relations ("-1" for itself)."""
        e = Element(rec.type, rec.label, rec.id)
        e._properties = {k: _copy_property(p) for k, p in rec.props.items()}
        rels = e._relations
        out = self._out.get(rec.id)
        if out:
            for pred, dsts in out.items():
                for d in dsts:
                    rels.append({"src": SELF, "type": pred, "dst": d, "state": True, "abstract": False})
        inc = self._in.get(rec.id)
        if inc:
            for pred, srcs in inc.items():
                for s in srcs:
                    if s != rec.id:  # a self loop is listed once, as outgoing
                        rels.append({"src": s, "type": pred, "dst": SELF, "state": True, "abstract": False})
        return e

    def _relations_of(self, eid) -> list:
        """Every (src, pred, dst) with ``eid`` at one end."""
        rels = [(eid, p, d) for p, dsts in self._out.get(eid, {}).items() for d in dsts]
        rels += [(s, p, eid) for p, srcs in self._in.get(eid, {}).items() for s in srcs if s != eid]
        return rels

    # --- index and mirror primitives ---------------------------------------------------------------------------

    def _index_add(self, rec):
        self._records[rec.id] = rec
        self._remember(rec.id, rec.id)
        self._by_type.setdefault(rec.type, {})[rec.id] = None
        self._by_label.setdefault(rec.label, {})[rec.id] = None
        self._store.addN((s, p, o, self._ctx) for s, p, o in rec.triples)

    def _index_remove(self, rec):
        """Forget a record whose relations are already unlinked (outgoing ones without their mirror triples)."""
        del self._records[rec.id]
        self._discard(self._by_type, rec.type, rec.id)
        self._discard(self._by_label, rec.label, rec.id)
        self._store.remove((self._uri(rec.id), None, None), self._ctx)  # data and outgoing relation triples
        self._uris.pop(rec.id, None)
        self._names.pop(rec.id, None)

    @staticmethod
    def _discard(index, key, eid):
        ids = index.get(key)
        if ids is not None:
            ids.pop(eid, None)
            if not ids:
                del index[key]

    def _link(self, s, p, d) -> bool:
        out = self._out.setdefault(s, {}).setdefault(p, {})
        if d in out:
            return False
        out[d] = None
        self._in.setdefault(d, {}).setdefault(p, {})[s] = None
        self._by_pred.setdefault(p, {})[(s, d)] = None
        self._store.add((self._uri(s), self._uri(p), self._uri(d)), self._ctx, quoted=False)
        return True

    def _unlink(self, s, p, d, mirror=True) -> bool:
        out = self._out.get(s, {}).get(p)
        if out is None or d not in out:
            return False
        del out[d]
        if not out:
            del self._out[s][p]
            if not self._out[s]:
                del self._out[s]
        inc = self._in[d][p]
        del inc[s]
        if not inc:
            del self._in[d][p]
            if not self._in[d]:
                del self._in[d]
        pairs = self._by_pred[p]
        del pairs[(s, d)]
        if not pairs:
            del self._by_pred[p]
        if mirror:
            self._store.remove((self._uri(s), self._uri(p), self._uri(d)), self._ctx)
        return True

    def _new_id(self, etype, label, desired, taken):
        """A new id and its number (-1 for label ids); ``taken``: ids of the same request."""
        if self._label_ids:
            eid = IdNumbers.label_id(label, lambda i: i in self._records or i in taken or
                                     self._is_ontology_individual(i), lambda n: self._canon(n, "id"))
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

    @staticmethod
    def _props_json(props) -> dict:
        return {k: [STORABLE[p.dataType()], p.values] for k, p in props.items()}

    def _record_json(self, rec, relations) -> dict:
        return {"id": rec.id, "type": rec.type, "label": rec.label, "p": self._props_json(rec.props),
                "r": [list(r) for r in relations]}

    @staticmethod
    def _props_from_json(data) -> dict:
        return {key: _stored_property(key, TYPE_BY_NAME[tname], list(values)) for key, (tname, values) in data.items()}

    # --- public API: read ----------------------------------------------------------------------------------------

    def __len__(self):
        return len(self._records)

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
            return self._canon(name)

    def __contains__(self, eid):
        return eid in self._records or self._names.get(eid) in self._records

    def ids(self) -> list[str]:
        """Ids of all elements, in insertion order."""
        with self.lock:
            return list(self._records)

    def has_element(self, eid) -> bool:
        with self.lock:
            try:
                return self._canon(eid) in self._records
            except WorldModelError:
                return False

    def _rec(self, eid, where="") -> _Record:
        canon = self._names.get(eid) if isinstance(eid, str) else None
        if canon is None:
            canon = self._canon(eid, f"{where}id" if where else "id")
        rec = self._records.get(canon)
        if rec is None:
            raise WorldModelError(f"{where}unknown element id {eid!r} (not in the context {self.context_id!r})")
        return rec

    def get_element(self, eid: str) -> Element:
        """A copy of the element ``eid`` with its relations. Raises WorldModelError: unknown id."""
        with self.lock:
            return self._element(self._rec(eid))

    def get_elements(self, ids: Iterable[str]) -> list[Element]:
        with self.lock:
            return [self._element(self._rec(i)) for i in ids]

    def get_template_element(self, name: str) -> Element:
        """The template individual ``name`` of the ontology as an Element (label and skiros:Template = name).

        Outgoing object-property triples become relations ``("-1", pred, other)``, incoming ones (except
        skiros:hasTemplate) ``(other, pred, "-1")``. Raises WorldModelError: no such individual.
        """
        with self.lock:
            canon = self._canon(name, "template")
            uri = self._uri(canon)
            graph = self._onto.graph
            types = [t for t in graph.objects(uri, RDF.type) if t != OWL.NamedIndividual and not isinstance(t, BNode)]
            if not types:
                raise WorldModelError(f"no individual named {name!r} in the ontology")
            light = self._onto.uri2lightstring
            etype = sorted(light(t) for t in types)[0]
            e = Element(etype, canon)
            has_template = self._uri(_HAS_TEMPLATE)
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
            return [self._element(self._records[i]) for i in self.get_recursive_ids(eid, rel_filter, type_filter)]

    def get_recursive_ids(self, eid: str, rel_filter: str = "skiros:sceneProperty", type_filter: str = "") -> list[str]:
        """The ids :meth:`get_recursive` returns, in the same order (depth first, root first)."""
        with self.lock:
            root = self._rec(eid).id
            preds = self._pred_set(rel_filter)
            types = self._type_list(type_filter)
            return self._preorder(root, preds, None if types is None else set(types))

    def _preorder(self, root, preds, types):
        records = self._records
        order, seen = [], {root}
        stack = [root]
        while stack:
            current = stack.pop()
            order.append(current)
            children = []
            for pred, dsts in self._out.get(current, {}).items():
                if preds is not None and pred not in preds:
                    continue
                for d in dsts:
                    if d not in seen and d in records and (types is None or records[d].type in types):
                        seen.add(d)
                        children.append(d)
            stack.extend(reversed(children))
        return order

    def _pred_set(self, pred):
        if pred in ("", None):
            return None
        canon = self._canon(pred, "relation filter")
        if not self._onto.is_object_property(canon):
            raise WorldModelError(f"unknown relation predicate {pred!r} (not an object property of the ontology)")
        return set(self._onto.sub_properties(canon))

    def _type_list(self, etype, what="type filter"):
        if etype in _ANY or etype is None:
            return None
        return self._onto.sub_classes(self._check_type(etype, what))

    def resolve_elements(self, template: Element) -> list[Element]:
        """Elements matching the template: type equal or a sub-class ("" or "Unknown": any), label equal
        (unless "" or "Unknown"), and every template property value present ("" or None: the key must exist)."""
        with self.lock:
            return [self._element(self._records[i]) for i in self.resolve_ids(template)]

    def resolve_ids(self, template: Element) -> list[str]:
        """The ids :meth:`resolve_elements` returns."""
        with self.lock:
            types = self._type_list(template.type, "resolve: template type")
            if template.label not in _ANY:
                candidates = list(self._by_label.get(template.label, ()))
                if types is not None:
                    records, wanted = self._records, set(types)
                    candidates = [i for i in candidates if records[i].type in wanted]
            elif types is not None:
                candidates = [i for t in types for i in self._by_type.get(t, ())]
            else:
                candidates = list(self._records)
            checks = []
            for prop in template.properties:
                key = self._canon(prop.key, "template property")
                checks.append((key, [v for v in prop.values if v not in ("", None)]))
            if not checks:
                return candidates
            result = []
            records = self._records
            for i in candidates:
                props = records[i].props
                for key, values in checks:
                    have = props.get(key)
                    if have is None or any(have.find(v) < 0 for v in values):
                        break
                else:
                    result.append(i)
            return result

    def get_relations(self, src: str = "", pred: str = "", dst: str = "") -> list[dict]:
        """Relations ``{"src", "type", "dst"}`` of the context between ``src`` and ``dst`` whose predicate is a
        sub-property of ``pred``; "" is a wildcard (the matching ids are filled in), "-1" is not."""
        return [{"src": s, "type": p, "dst": d} for s, p, d in self.get_relation_triples(src, pred, dst)]

    def get_relation_triples(self, src: str = "", pred: str = "", dst: str = "") -> list[tuple]:
        """:meth:`get_relations` as ``(src, pred, dst)`` tuples."""
        with self.lock:
            preds = self._pred_set(pred)
            s = self._canon(src, "subject") if src != "" else ""
            d = self._canon(dst, "object") if dst != "" else ""
            result = []
            if s:
                for p, dsts in self._out.get(s, {}).items():
                    if preds is None or p in preds:
                        if d:
                            if d in dsts:
                                result.append((s, p, d))
                        else:
                            result.extend((s, p, x) for x in dsts)
            elif d:
                for p, srcs in self._in.get(d, {}).items():
                    if preds is None or p in preds:
                        result.extend((x, p, d) for x in srcs)
            else:
                for p in (self._onto.sub_properties(self._canon(pred)) if preds is not None else list(self._by_pred)):
                    result.extend((a, p, b) for a, b in self._by_pred.get(p, ()))
            return result

    def schema_problems(self, limit: int = 5) -> list[str]:
        """What this context uses that the ontology does not define (any more): types of elements, relation
        predicates, individuals that relations point to. Empty when the context could be saved and loaded again.
        Call after a change of the ontology (it forgets what it learnt about names first)."""
        with self.lock:
            self.ontology_changed()
            problems = []
            for t, ids in list(self._by_type.items()):
                try:
                    self._check_type(t, "")
                except WorldModelError:
                    problems.append(f"{t} is the type of {len(ids)} element(s), e.g. {next(iter(ids))}")
            for p, pairs in list(self._by_pred.items()):
                try:
                    self._check_predicate(p, "")
                except WorldModelError:
                    s, d = next(iter(pairs))
                    problems.append(f"{p} is the predicate of {len(pairs)} relation(s), e.g. {s} {p} {d}")
            for d, preds in list(self._in.items()):
                if d not in self._records and not self._is_ontology_individual(d):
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
            elements = list(elements)
            prepared, taken, old_ids = [], {}, []
            try:
                for e in elements:
                    if not isinstance(e, Element):
                        raise WorldModelError(f"add: {e!r} is not an Element")
                    where = f"add {e.printState()}"
                    etype = self._check_type(e.type, where)
                    label = self._label(e, where)
                    desired = -1 if self._label_ids else e.getIdNumber()
                    eid, number = self._new_id(etype, label, desired, taken)
                    taken[eid] = number
                    old_ids.append((e, e.id))
                    self_ids = {SELF, eid} | ({e.id} if e.id else set())
                    e._id = eid
                    self._parse(e, "add")
                    where = f"add {e.printState()}"
                    etype = self._check_type(e.type, where)
                    label = self._label(e, where)
                    props = self._make_props(e, where)
                    rels = self._make_relations(e, eid, self_ids, where, taken)
                    rec = _Record(eid, etype, label, props)
                    if props.get(_TEMPLATE) and props[_TEMPLATE].values:
                        target = self._safe_canon(props[_TEMPLATE].values[0])
                        if target and self._is_ontology_individual(target):
                            rels.append((eid, self._canon(_HAS_TEMPLATE), target))
                    prepared.append((rec, rels))
                self._check_acyclic([r for _, rels in prepared for r in rels], "add")
                entries = [{"op": "add", "e": self._record_json(rec, rels)} for rec, rels in prepared]
                for entry in entries:
                    self._journal(entry)
            except Exception:
                for e, old in old_ids:
                    e._id = old
                raise
            added_rels = []
            for rec, _rels in prepared:
                rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
                self._index_add(rec)
                if taken[rec.id] >= 0:
                    self._ids.commit(taken[rec.id])
            for _rec, rels in prepared:
                for r in rels:
                    if self._link(*r):
                        added_rels.append(r)
            result = [self._element(rec) for rec, _ in prepared]
            for entry in entries:
                self._journaled(entry)
            self._notify_relations(added_rels, (), author)
            self._notify("add", result, None, author)
            return result

    def _safe_canon(self, name):
        try:
            return self._canon(name)
        except WorldModelError:
            return None

    def update_element(self, e: Element, author: str = "") -> Element:
        """Replace an element's type, label, properties and relations (both directions) with those of ``e``.
        Returns the stored element. Raises WorldModelError: unknown id, type, predicate or relation end."""
        return self.update_elements([e], author)[0]

    def update_elements(self, elements: Iterable[Element], author: str = "") -> list[Element]:
        """Update several elements, all or none (see :meth:`update_element`)."""
        with self.lock:
            prepared = []
            for e in elements:
                where = f"update {e.printState()}"
                rec = self._rec(e.id, f"{where}: ")
                self._parse(e, "update")
                etype = self._check_type(e.type, where)
                label = self._label(e, where)
                props = self._make_props(e, where)
                rels = self._make_relations(e, rec.id, {SELF, rec.id, e.id}, where)
                prepared.append((_Record(rec.id, etype, label, props), rels))
            removed_now = [r for new, rels in prepared for r in self._relations_of(new.id) if r not in set(rels)]
            self._check_acyclic([r for _, rels in prepared for r in rels], "update", removed_now)
            entries = [{"op": "update", "e": self._record_json(new, rels)} for new, rels in prepared]
            for entry in entries:
                self._journal(entry)
            added, removed, stored = [], [], []
            for new, rels in prepared:
                old = self._records[new.id]
                new.triples = self._make_triples(new.id, new.type, new.label, new.props)
                self._replace(old, new)
                wanted = dict.fromkeys(rels)
                for r in self._relations_of(new.id):
                    if r not in wanted and self._unlink(*r):
                        removed.append(r)
                for r in wanted:
                    if self._link(*r):
                        added.append(r)
                stored.append(new)
            result = [self._element(rec) for rec in stored]
            for entry in entries:
                self._journaled(entry)
            self._notify_relations(added, removed, author)
            self._notify("update", result, None, author)
            return result

    def _replace(self, old, new):
        """Swap the record of an id, writing only the changed mirror triples."""
        if old.type != new.type:
            self._discard(self._by_type, old.type, old.id)
            self._by_type.setdefault(new.type, {})[new.id] = None
        if old.label != new.label:
            self._discard(self._by_label, old.label, old.id)
            self._by_label.setdefault(new.label, {})[new.id] = None
        self._records[new.id] = new
        keep = set(new.triples)
        for t in old.triples:
            if t not in keep:
                self._store.remove(t, self._ctx)
        had = set(old.triples)
        self._store.addN((s, p, o, self._ctx) for s, p, o in new.triples if (s, p, o) not in had)

    def update_properties(self, e: Element, author: str = "", reasoner=None) -> Element:
        """Replace an element's label and properties (relations and type untouched).

        With ``reasoner`` (a hosted reasoner or its class name) only the properties that reasoner owns
        (``getAssociatedProperties`` and ``getAssociatedData``) are written; the others stay.
        Returns the stored element. Raises WorldModelError."""
        return self.update_properties_many([e], author, reasoner)[0]

    def update_properties_many(self, elements: Iterable[Element], author: str = "", reasoner=None) -> list[Element]:
        """:meth:`update_properties` for several elements, all or none."""
        with self.lock:
            keys = None
            if reasoner not in (None, ""):
                r = self.get_reasoner(reasoner) if isinstance(reasoner, str) else reasoner
                keys = set()
                for k in list(r.getAssociatedProperties()) + list(r.getAssociatedData()):
                    canon = self._safe_canon(k) if isinstance(k, str) and not k.startswith(":") else None
                    if canon:
                        keys.add(canon)
            prepared = []
            for e in elements:
                where = f"update_properties {e.printState()}"
                rec = self._rec(e.id, f"{where}: ")
                self._parse(e, "update")
                label = self._label(e, where)
                props = self._make_props(e, where)
                if keys is not None:
                    merged = {k: p for k, p in rec.props.items() if k not in keys}
                    merged.update((k, p) for k, p in props.items() if k in keys)
                    props = merged
                    label = rec.label
                prepared.append(_Record(rec.id, rec.type, label, props))
            entries = [{"op": "props", "id": new.id, "label": new.label, "p": self._props_json(new.props)}
                       for new in prepared]
            for entry in entries:
                self._journal(entry)
            for new in prepared:
                old = self._records[new.id]
                new.triples = self._make_triples(new.id, new.type, new.label, new.props)
                self._replace(old, new)
            result = [self._element(rec) for rec in prepared]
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
                rec = self._rec(eid, "remove: ")
                recs[rec.id] = rec
            return self._remove(list(recs.values()), author, action, None)

    def _remove(self, recs, author, action, announced):
        if not self._label_ids and any(rec.id == SCENE_ROOT for rec in recs):
            raise WorldModelError(f"{action}: the scene root {SCENE_ROOT} cannot be removed (reset or load the scene "
                                  "instead)")
        elements = [self._element(rec) for rec in recs]
        for e in elements:
            self._parse(e, "remove")
        entry = {"op": "remove", "ids": [rec.id for rec in recs]}
        self._journal(entry)
        removed = []
        for rec in recs:
            for r in self._relations_of(rec.id):
                if self._unlink(*r, mirror=r[0] != rec.id):
                    removed.append(r)
            self._index_remove(rec)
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
            order, requested = {}, []
            for x in ids:
                eid = x.id if isinstance(x, Element) else x
                rec = self._rec(eid, "remove_recursive: ")
                requested.append(self._element(rec))
                for i in self.get_recursive_ids(rec.id, rel_filter, type_filter):
                    order[i] = None
            recs = [self._records[i] for i in order]
            return self._remove(recs, author, "remove_recursive", requested)

    def set_relation(self, src: str, pred: str, dst: str, value: bool = True, author: str = "") -> bool:
        """Add (value True) or remove a relation between two elements. Returns whether the context changed.
        Raises WorldModelError: unknown element or predicate, or a spatial relation that would make a cycle."""
        with self.lock:
            where = f"set_relation {src}-{pred}-{dst}"
            p = self._check_predicate(pred, where)
            s = self._rec(src, f"{where}: ").id
            d = self._canon(dst, f"{where}: object")
            if d not in self._records and not self._is_ontology_individual(d):
                raise WorldModelError(f"{where}: unknown element id {dst!r} (not in the context {self.context_id!r})")
            exists = d in self._out.get(s, {}).get(p, ())
            if exists == bool(value):
                return False
            if value:
                self._check_acyclic([(s, p, d)], where)
            entry = {"op": "rel", "r": [s, p, d], "v": bool(value)}
            self._journal(entry)
            if value:
                self._link(s, p, d)
            else:
                self._unlink(s, p, d)
            self._journaled(entry)
            self._notify("add" if value else "remove", [], {"src": s, "type": p, "dst": d}, author)
            return True

    # --- reset, load, save ---------------------------------------------------------------------------------------

    def _clear(self):
        records = list(self._records.values())
        self._records.clear()
        self._by_type.clear()
        self._by_label.clear()
        self._out.clear()
        self._in.clear()
        self._by_pred.clear()
        self._ids.clear()
        self._names.clear()
        self._uris.clear()
        for rec in records:  # per subject: three times faster than one pattern over the context in rdflib
            self._store.remove((self._uri(rec.id), None, None), self._ctx)
        self._store.remove((None, None, None), self._ctx)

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
                props = self._make_props(root, "reset")
                rec = _Record(SCENE_ROOT, self._check_type(root.type, "reset"), root.label, props)
            entry = {"op": "reset", "template": scene_template}
            self._journal(entry)
            self._clear()
            if root is not None:
                rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
                self._index_add(rec)
                self._ids.use(rec.id)
                template = self._safe_canon(scene_template)
                if template and self._is_ontology_individual(template):
                    self._link(rec.id, self._canon(_HAS_TEMPLATE), template)
            self._journaled(entry)
            self._notify("reset", [], None, author)

    def read_file(self, path) -> Graph:
        """Parse a Turtle file (no lock needed). Raises WorldModelError naming the file and line of a syntax
        error."""
        try:
            return parse_turtle(path)
        except TurtleError as e:
            raise WorldModelError(str(e)) from None

    def _records_from_graph(self, graph, where) -> tuple[list, list]:
        """Records and relations of the NamedIndividuals of a parsed file (validated, not stored)."""
        light = self._onto.uri2lightstring
        subjects = {}
        for s in graph.subjects(RDF.type, OWL.NamedIndividual):
            if isinstance(s, URIRef):
                subjects[s] = self._canon(light(s), f"{where}: id")
        records, relations = [], []
        for s, eid in subjects.items():
            types, label, props = [], None, {}
            for p, o in graph.predicate_objects(s):
                if p == RDF.type:
                    if o != OWL.NamedIndividual and isinstance(o, URIRef):
                        types.append(light(o))
                elif p == RDFS.label and isinstance(o, Literal) and label is None:
                    label = str(o)
                elif isinstance(o, Literal):
                    key = self._canon(light(p), f"{where}: {eid}: property")
                    value = value_of(o)
                    dtype = list if isinstance(value, list) else type(value)
                    prop = props.get(key)
                    if prop is None:
                        props[key] = prop = Property(key, dtype)
                    if prop.dataType() is not dtype and not (prop.dataType() is float and dtype is int):
                        raise WorldModelError(f"{where}: {eid}: property {key} mixes {prop.dataType().__name__} and "
                                              f"{dtype.__name__} values")
                    prop._values.append(float(value) if prop.dataType() is float else value)
                elif isinstance(o, URIRef):
                    pred = self._check_predicate(light(p), f"{where}: {eid}")
                    relations.append((eid, pred, self._canon(light(o), f"{where}: {eid}: object")))
            if not types:
                raise WorldModelError(f"{where}: individual {eid} has no type")
            known = []
            for t in sorted(types):
                try:
                    known.append(self._check_type(t, f"{where}: {eid}"))
                except WorldModelError:
                    pass
            if not known:
                raise WorldModelError(f"{where}: individual {eid}: unknown type {sorted(types)[0]!r} (not a class of "
                                      "the ontology)")
            for key, prop in props.items():
                try:
                    prop._values = checked_values(prop.values, prop.dataType())
                except (TypeError, ValueError) as e:
                    raise WorldModelError(f"{where}: {eid}: property {key}: {e}") from None
                if key in POSE_KEYS and any(not math.isfinite(v) for v in prop.values if isinstance(v, float)):
                    raise WorldModelError(f"{where}: {eid}: property {key}: a pose must be finite")
            records.append(_Record(eid, known[0], label if label is not None else "", props))
        ids = set(subjects.values())
        for s, p, d in relations:
            if d not in ids and not self._is_ontology_individual(d):
                raise WorldModelError(f"{where}: relation {s}-{p}-{d}: unknown object {d} (neither an individual of "
                                      "the file nor of the ontology)")
        return records, relations

    def _check_file_acyclic(self, relations, where):
        spatial = self._spatial_preds()
        children: dict = {}
        for s, p, d in relations:
            if p in spatial:
                if s == d:
                    raise WorldModelError(f"{where}: {s} is spatially related to itself")
                children.setdefault(s, set()).add(d)
        state: dict = {}  # 1 visiting, 2 done
        for start in children:
            if state.get(start):
                continue
            stack = [(start, iter(children.get(start, ())))]
            state[start] = 1
            while stack:
                node, it = stack[-1]
                nxt = next(it, None)
                if nxt is None:
                    state[node] = 2
                    stack.pop()
                elif state.get(nxt) == 1:
                    raise WorldModelError(f"{where}: the spatial relations of {nxt} form a cycle")
                elif not state.get(nxt):
                    state[nxt] = 1
                    stack.append((nxt, iter(children.get(nxt, ()))))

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
        records, relations = self._records_from_graph(graph, where)
        self._check_file_acyclic(relations, where)
        by_id = {rec.id: rec for rec in records}
        if not self._label_ids and SCENE_ROOT not in by_id:
            raise WorldModelError(f"{where}: not a scene: it has no {SCENE_ROOT} (the root every scene hangs from); "
                                  "nothing was loaded")
        for eid, props in (empty_properties or {}).items():
            rec = by_id.get(eid)
            if rec is not None:
                for key, tname in props.items():
                    rec.props.setdefault(key, Property(key, TYPE_BY_NAME.get(tname, str)))
        with self.lock:
            for rec in records:
                rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
            entry = {"op": "load", "path": os.path.abspath(os.fspath(path)) if path is not None else where}
            self._journal(entry)
            self._clear()
            for rec in records:
                self._index_add(rec)
                self._ids.use(rec.id)
            for r in relations:
                self._link(*r)
            self._journaled(entry)
            self._notify("reset", [], None, author)
            return len(records)

    def capture(self):
        """A consistent copy of the context to write out without holding the lock (cheap: stored records are
        never changed, only replaced; the relation index is copied)."""
        with self.lock:
            return (list(self._records.values()),
                    {s: {p: list(d) for p, d in preds.items()} for s, preds in self._out.items()},
                    self._onto.namespaces())

    def to_turtle(self, header: str = "", state=None) -> str:
        """The context (or a :meth:`capture` of it) as Turtle text (one block per individual, with its
        outgoing relations). Only :meth:`capture` holds the lock."""
        records, out, namespaces = state if state is not None else self.capture()
        return to_turtle(records, out, namespaces, lambda canon: str(self._uri(canon)), header)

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
                return self._apply(entry)
            finally:
                self.recorder, self._listeners, self._reasoners = saved

    def _exists(self, eid):
        return eid in self._records or self._is_ontology_individual(eid)

    def _apply(self, entry) -> list[str]:
        lost = []
        op = entry.get("op")
        if op in ("add", "update"):
            data = entry["e"]
            eid = self._canon(data["id"], "id")
            rec = _Record(eid, self._check_type(data["type"], f"replay {eid}"), data.get("label", ""),
                          self._props_from_json(data.get("p", {})))
            rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
            rels = []
            for s, p, d in data.get("r", []):
                rels.append((self._canon(s), self._check_predicate(p, f"replay {eid}"), self._canon(d)))
            old = self._records.get(eid)
            if old is None:
                self._index_add(rec)
                self._ids.use(eid)
            else:
                self._replace(old, rec)
            wanted = dict.fromkeys(rels)
            if op == "update" or old is not None:
                for r in self._relations_of(eid):
                    if r not in wanted:
                        self._unlink(*r)
            for s, p, d in wanted:
                if self._exists(s) and self._exists(d):
                    self._link(s, p, d)
                else:
                    lost.append(f"relation {s} {p} {d}: {d if self._exists(s) else s} is unknown")
        elif op == "props":
            old = self._rec(entry["id"])
            rec = _Record(old.id, old.type, entry.get("label", old.label), self._props_from_json(entry.get("p", {})))
            rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
            self._replace(old, rec)
        elif op == "remove":
            for eid in entry.get("ids", []):
                rec = self._records.get(self._canon(eid))
                if rec is not None:
                    for r in self._relations_of(rec.id):
                        self._unlink(*r, mirror=r[0] != rec.id)
                    self._index_remove(rec)
                    self._ids.release(rec.id)
        elif op == "rel":
            s, p, d = entry["r"]
            s, p, d = self._canon(s), self._check_predicate(p, "replay"), self._canon(d)
            if entry.get("v", True):
                if s in self._records and self._exists(d):
                    self._link(s, p, d)
                else:
                    lost.append(f"relation {s} {p} {d}: {d if s in self._records else s} is unknown")
            else:
                self._unlink(s, p, d)
        elif op == "reset":
            self.reset(entry.get("template", "skiros:blank_scene"))
        elif op == "load":
            self.load(entry["path"])
        else:
            raise WorldModelError(f"unknown journal record {entry!r}")
        return lost
