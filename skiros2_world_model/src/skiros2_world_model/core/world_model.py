"""The scene store of the world model: individuals kept as Elements, with indexes, mirrored into rdflib.

The master copy of each individual is a record in a dict ``id -> record``; indexes are kept current on every
change: ids by exact type, ids by label, outgoing and incoming relations per id (predicate -> ids) and relation
pairs per predicate. ``get_element``, ``resolve_elements``, ``get_relations`` and ``get_recursive`` answer from
them and never scan the graph or run SPARQL, so their cost does not grow with the size of the scene.

The scene is also written, on every change, into one named graph of the ontology's rdflib Dataset (the mirror), so
that SPARQL over the whole graph and saving to Turtle see it. The triple mapping (reference §4.3):

- ``(id rdf:type owl:NamedIndividual)``, ``(id rdf:type <type>)``, ``(id rdfs:label "<label>")``;
- one literal per property value (multi-valued properties keep all their values): str ``xsd:string``, float
  ``xsd:double``, int ``xsd:integer``, bool ``xsd:boolean``, dict and list ``rdf:JSON`` (JSON text);
- one triple per relation ``(src pred dst)``.

Every public method holds one lock (the ontology's RLock, shared, so the mirror and SPARQL never race) and either
fully succeeds or raises :class:`WorldModelError` naming what was wrong, leaving the scene unchanged. Reasoners
(:class:`skiros2_common.core.discrete_reasoner.DiscreteReasoner`) see every add/update/remove first through their
``parse(element, action)``; they get ``init(world_model)`` and may call back from their own thread.

Change listeners are called (inside the lock, so in the order of the changes) with
``(action, elements, relation, author)``: one call per relation added or removed (action "add"/"remove",
``relation`` a dict ``{"src", "type", "dst"}``, no elements), then one per operation (action "add", "update",
"remove", "remove_recursive" or "reset", the elements concerned, ``relation`` None).
"""

from __future__ import annotations

import copy
import json
import math
import os
import re
import tempfile
from collections.abc import Callable, Iterable

from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, URIRef

import skiros2_common.tools.logger as log
from skiros2_common.core.property import Property
from skiros2_common.core.world_element import SELF, Element
from skiros2_common.tools.id_generator import IdGen

from .ontology import Ontology, OntologyError

__all__ = ["SCENE_ROOT", "WorldModel", "WorldModelError"]

_TAG = "WorldModel"
SCENE_ROOT = "skiros:Scene-0"
"""Id of the root of every scene."""
_HAS_TEMPLATE = "skiros:hasTemplate"
_TEMPLATE = "skiros:Template"
_ANY = ("", "Unknown")  # a template type or label that matches anything

_STORABLE = {str: "str", float: "float", int: "int", bool: "bool", dict: "dict", list: "list"}
_TYPE_BY_NAME = {name: cls for cls, name in _STORABLE.items()}
_INT_TYPES = {XSD.integer, XSD.int, XSD.long, XSD.short, XSD.byte, XSD.nonNegativeInteger, XSD.positiveInteger,
              XSD.negativeInteger, XSD.nonPositiveInteger, XSD.unsignedInt, XSD.unsignedLong, XSD.unsignedShort,
              XSD.unsignedByte}
_FLOAT_TYPES = {XSD.double, XSD.float, XSD.decimal}
_DATATYPES = {str: XSD.string, float: XSD.double, bool: XSD.boolean, int: XSD.integer, dict: RDF.JSON,
              list: RDF.JSON}
_SAFE_LOCAL = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")


class WorldModelError(Exception):
    """A refused world-model operation; the message says what was wrong. The scene is unchanged."""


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


def _float_lexical(value):
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "INF" if value > 0 else "-INF"
    return repr(value)


def _parse_error_text(exc):
    """``line N: why`` from an rdflib parser exception."""
    lines = getattr(exc, "lines", None)
    why = getattr(exc, "_why", None)
    if isinstance(lines, int) and why:
        return f"line {lines + 1}: {why}"
    text = str(exc)
    found = re.search(r"at line (\d+)", text)
    reason = re.search(r"Bad syntax \((.*?)\) at \^", text, re.S)
    if found:
        return f"line {found.group(1)}: {reason.group(1) if reason else text.strip().splitlines()[-1]}"
    return " ".join(text.split())[:500] or type(exc).__name__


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
        self._ids = IdGen()
        self._number_users: dict[int, int] = {}
        self._names: dict = {}  # any spelling -> canonical lightstring
        self._uris: dict = {}  # canonical lightstring -> URIRef
        self._known_classes: set = set()
        self._known_preds: set = set()
        self._literals: dict = {t: {} for t in _STORABLE}
        self._reasoners: list = []
        self._listeners: list[Callable] = []
        self.recorder: Callable[[dict], None] | None = None
        """Called with a JSON-able record of every change, inside the lock, before the method returns (journal)."""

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
        """The canonical lightstring of a name (``Foo`` and ``:Foo`` -> ``skiros:Foo``)."""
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
        canon = self._onto.uri2lightstring(uri)
        if len(self._names) > 200_000:
            self._names.clear()
        self._names[name] = canon
        self._names[canon] = canon
        self._uris[canon] = uri
        return canon

    def _uri(self, canon) -> URIRef:
        uri = self._uris.get(canon)
        if uri is None:
            uri = self._onto.lightstring2uri(canon)
            self._uris[canon] = uri
        return uri

    def ontology_changed(self):
        """Forget what was learnt about names and terms (call after the ontology changed)."""
        with self.lock:
            self._names.clear()
            self._uris.clear()
            self._known_classes.clear()
            self._known_preds.clear()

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
        return canon

    def _is_ontology_individual(self, canon) -> bool:
        with self.lock:
            if canon in self._records:
                return False
            try:
                uri = self._uri(canon)
            except OntologyError:
                return False
            return any(True for _ in self._onto.graph.triples((uri, RDF.type, None)))

    # --- element <-> record -------------------------------------------------------------------------------------

    def _literal(self, value, dtype):
        """The mirror literal of a property value (cached: rdflib's Literal() costs 3-7 µs)."""
        if dtype is str:
            key = value
        elif dtype is float:
            key = _float_lexical(float(value))
        elif dtype is bool:
            key = "true" if value else "false"
        elif dtype is int:
            key = str(int(value))
        else:
            key = json.dumps(value)
        cache = self._literals[dtype]
        lit = cache.get(key)
        if lit is None:
            lit = Literal(key, datatype=_DATATYPES[dtype])
            if len(cache) > 50_000:
                cache.clear()
            cache[key] = lit
        return lit

    def _make_props(self, element, where) -> dict:
        props = {}
        for prop in element.properties:
            key = self._canon(prop.key, f"{where}: property")
            dtype = prop.dataType()
            if dtype is tuple:
                dtype = list
            if dtype not in _STORABLE:
                raise WorldModelError(f"{where}: property {prop.key!r} holds {getattr(dtype, '__name__', dtype)} "
                                      "values, which cannot be stored (use str, float, int, bool, dict or list)")
            values = prop.values
            try:
                if dtype is float:
                    values = [float(v) for v in values]
                elif dtype is int:
                    values = [int(v) for v in values]
                elif dtype is list or dtype is dict:  # a JSON round trip checks and copies the values
                    values = json.loads(json.dumps([list(v) if dtype is list else v for v in values]))
                else:
                    values = list(values)
            except (TypeError, ValueError) as e:
                raise WorldModelError(f"{where}: property {prop.key!r}: values {values!r} cannot be stored: {e}") from None
            if key in props and props[key].values:
                raise WorldModelError(f"{where}: property {prop.key!r} given twice (as {key})")
            new = Property(key, dtype)
            new._values = values
            props[key] = new
        return props

    def _make_triples(self, eid, etype, label, props) -> tuple:
        s = self._uri(eid)
        triples = [(s, RDF.type, OWL.NamedIndividual), (s, RDF.type, self._uri(etype)), (s, RDFS.label, Literal(label))]
        for key, prop in props.items():
            p = self._uri(key)
            dtype = prop.dataType()
            for v in prop.values:
                triples.append((s, p, self._literal(v, dtype)))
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
        self._by_type.setdefault(rec.type, {})[rec.id] = None
        self._by_label.setdefault(rec.label, {})[rec.id] = None
        self._store.addN((s, p, o, self._ctx) for s, p, o in rec.triples)

    def _index_remove(self, rec):
        """Forget a record whose relations are already unlinked (outgoing ones without their mirror triples)."""
        del self._records[rec.id]
        self._discard(self._by_type, rec.type, rec.id)
        self._discard(self._by_label, rec.label, rec.id)
        self._store.remove((self._uri(rec.id), None, None), self._ctx)  # data and outgoing relation triples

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

    def _use_number(self, eid):
        n = Element(eid=eid).getIdNumber() if not self._label_ids else -1
        if n >= 0:
            if not self._ids.hasId(n):
                self._ids.getId(n)
            self._number_users[n] = self._number_users.get(n, 0) + 1

    def _release_number(self, eid):
        n = Element(eid=eid).getIdNumber() if not self._label_ids else -1
        if n >= 0 and n in self._number_users:
            self._number_users[n] -= 1
            if self._number_users[n] <= 0:
                del self._number_users[n]
                self._ids.removeId(n)

    def _new_id(self, etype, label, desired, taken):
        if self._label_ids:
            base = label or "unknown"
            eid, i = self._canon(base, "id"), 0
            while eid in self._records or eid in taken:
                i += 1
                eid = self._canon(f"{base}_{i}", "id")
            return eid, -1
        while True:
            n = self._ids.getId(desired)
            eid = f"{etype}-{n}"
            if eid not in self._records and eid not in taken:
                return eid, n
            desired = -1  # defensive: the number is taken by an element IdGen does not know of

    # --- notifications ------------------------------------------------------------------------------------------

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

    def _record(self, entry):
        if self.recorder is not None:
            self.recorder(entry)

    def _parse(self, element, action):
        for r in list(self._reasoners):
            try:
                ok = r.parse(element, action)
            except Exception as e:
                raise WorldModelError(f"reasoner {r.__class__.__name__} failed on {action} of "
                                      f"{element.printState()}: {type(e).__name__}: {e}") from e
            if ok is False:
                raise WorldModelError(f"reasoner {r.__class__.__name__} rejected the {action} of {element.printState()}")

    # --- journal records ----------------------------------------------------------------------------------------

    @staticmethod
    def _props_json(props) -> dict:
        return {k: [_STORABLE[p.dataType()], p.values] for k, p in props.items()}

    def _record_json(self, rec, relations) -> dict:
        return {"id": rec.id, "type": rec.type, "label": rec.label, "p": self._props_json(rec.props),
                "r": [list(r) for r in relations]}

    @staticmethod
    def _props_from_json(data) -> dict:
        props = {}
        for key, (tname, values) in data.items():
            prop = Property(key, _TYPE_BY_NAME[tname])
            prop._values = list(values)
            props[key] = prop
        return props

    # --- public API: read ----------------------------------------------------------------------------------------

    def __len__(self):
        return len(self._records)

    @property
    def last_id(self) -> int:
        """The highest id number handed out since the last reset or load (-1: none)."""
        return self._ids.getLastId()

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
            raise WorldModelError(f"{where}unknown element id {eid!r} (not in the {self.context_id})")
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
                    key, value = light(p), self._value(o)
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
        """Relations ``{"src", "type", "dst"}`` of the scene between ``src`` and ``dst`` whose predicate is a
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

    # --- public API: modify --------------------------------------------------------------------------------------

    def add_element(self, e: Element, author: str = "") -> Element:
        """Add an element; its id becomes ``<type>-<n>`` (its own number if free, else the lowest free one) and is
        written into ``e``. Relations with "-1" at one end are the element's; the other end must exist.
        Returns the stored element (a copy). Raises WorldModelError."""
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
                    label = e.label if isinstance(e.label, str) else str(e.label)
                    desired = -1 if self._label_ids else e.getIdNumber()
                    eid, number = self._new_id(etype, label, desired, taken)
                    taken[eid] = number
                    old_ids.append((e, e.id))
                    self_ids = {SELF, eid} | ({e.id} if e.id else set())
                    e._id = eid
                    self._parse(e, "add")
                    where = f"add {e.printState()}"
                    etype = self._check_type(e.type, where)
                    label = e.label if isinstance(e.label, str) else str(e.label)
                    props = self._make_props(e, where)
                    rels = self._make_relations(e, eid, self_ids, where, taken)
                    prepared.append((e, _Record(eid, etype, label, props), rels))
            except Exception:
                for number in taken.values():
                    if number >= 0 and number not in self._number_users:
                        self._ids.removeId(number)
                for e, old in old_ids:
                    e._id = old
                raise
            added_rels, stored = [], []
            for _e, rec, rels in prepared:
                if rec.props.get(_TEMPLATE) and rec.props[_TEMPLATE].values:
                    target = self._names.get(rec.props[_TEMPLATE].values[0]) or self._safe_canon(
                        rec.props[_TEMPLATE].values[0])
                    if target and self._is_ontology_individual(target):
                        rels.append((rec.id, self._canon(_HAS_TEMPLATE), target))
                rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
                self._index_add(rec)
                if rec.id in taken and taken[rec.id] >= 0:
                    self._number_users[taken[rec.id]] = self._number_users.get(taken[rec.id], 0) + 1
                stored.append((rec, rels))
            for _rec, rels in stored:
                for r in rels:
                    if self._link(*r):
                        added_rels.append(r)
            result = [self._element(rec) for rec, _ in stored]
            for rec, rels in stored:
                self._record({"op": "add", "e": self._record_json(rec, rels)})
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
                label = e.label if isinstance(e.label, str) else str(e.label)
                props = self._make_props(e, where)
                rels = self._make_relations(e, rec.id, {SELF, rec.id, e.id}, where)
                prepared.append((_Record(rec.id, etype, label, props), rels))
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
                self._record({"op": "update", "e": self._record_json(new, self._relations_of(new.id))})
            result = [self._element(rec) for rec in stored]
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
                label = e.label if isinstance(e.label, str) else str(e.label)
                props = self._make_props(e, where)
                if keys is not None:
                    merged = {k: p for k, p in rec.props.items() if k not in keys}
                    merged.update((k, p) for k, p in props.items() if k in keys)
                    props = merged
                    label = rec.label
                prepared.append(_Record(rec.id, rec.type, label, props))
            stored = []
            for new in prepared:
                old = self._records[new.id]
                new.triples = self._make_triples(new.id, new.type, new.label, new.props)
                self._replace(old, new)
                stored.append(new)
                self._record({"op": "props", "id": new.id, "label": new.label, "p": self._props_json(new.props)})
            result = [self._element(rec) for rec in stored]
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
        elements = [self._element(rec) for rec in recs]
        for e in elements:
            self._parse(e, "remove")
        removed = []
        for rec in recs:
            for r in self._relations_of(rec.id):
                if self._unlink(*r, mirror=r[0] != rec.id):
                    removed.append(r)
            self._index_remove(rec)
            self._release_number(rec.id)
        self._record({"op": "remove", "ids": [rec.id for rec in recs]})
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
        """Add (value True) or remove a relation between two elements. Returns whether the scene changed.
        Raises WorldModelError: unknown element or predicate."""
        with self.lock:
            where = f"set_relation {src}-{pred}-{dst}"
            p = self._check_predicate(pred, where)
            s = self._rec(src, f"{where}: ").id
            d = self._canon(dst, f"{where}: object")
            if d not in self._records and not self._is_ontology_individual(d):
                raise WorldModelError(f"{where}: unknown element id {dst!r} (not in the {self.context_id})")
            changed = self._link(s, p, d) if value else self._unlink(s, p, d)
            if changed:
                self._record({"op": "rel", "r": [s, p, d], "v": bool(value)})
                self._notify("add" if value else "remove", [], {"src": s, "type": p, "dst": d}, author)
            return changed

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
        self._number_users.clear()
        for rec in records:  # per subject: three times faster than one pattern over the context in rdflib
            self._store.remove((self._uri(rec.id), None, None), self._ctx)
        self._store.remove((None, None, None), self._ctx)

    def reset(self, scene_template: str | None = "skiros:blank_scene", author: str = ""):
        """Empty the context; the scene gets its root ``skiros:Scene-0`` from the template individual (else a
        bare ``Element("skiros:Scene")``). ``scene_template=None``: no root."""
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
            self._clear()
            if root is not None:
                rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
                self._index_add(rec)
                self._use_number(rec.id)
                template = self._safe_canon(scene_template)
                if template and self._is_ontology_individual(template):
                    self._link(rec.id, self._canon(_HAS_TEMPLATE), template)
            self._record({"op": "reset", "template": scene_template})
            self._notify("reset", [], None, author)

    def _value(self, lit: Literal):
        dt = lit.datatype
        text = str(lit)
        if dt is None or dt == XSD.string:
            return text
        if dt == XSD.boolean:
            return text.strip().lower() in ("true", "1")
        if dt in _INT_TYPES:
            try:
                return int(text)
            except ValueError:
                return text
        if dt in _FLOAT_TYPES:
            try:
                return float(text)
            except ValueError:
                return text
        if dt == RDF.JSON:
            try:
                return json.loads(text)
            except ValueError:
                return text
        return text

    def read_file(self, path) -> Graph:
        """Parse a Turtle file. Raises WorldModelError naming the file and line of a syntax error."""
        path = os.fspath(path)
        if not os.path.isfile(path):
            raise WorldModelError(f"{path}: no such file")
        graph = Graph(bind_namespaces="none")
        try:
            graph.parse(path, format="turtle")
        except Exception as e:  # rdflib's parsers raise many unrelated types
            raise WorldModelError(f"{path}: Turtle syntax error at {_parse_error_text(e)}") from None
        return graph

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
                    value = self._value(o)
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
            records.append(_Record(eid, known[0], label if label is not None else "", props))
        ids = set(subjects.values())
        for s, p, d in relations:
            if d not in ids and not self._is_ontology_individual(d):
                raise WorldModelError(f"{where}: relation {s}-{p}-{d}: unknown object {d} (neither an individual of "
                                      "the file nor of the ontology)")
        return records, relations

    def load(self, path, author: str = "", empty_properties: dict | None = None, graph: Graph | None = None):
        """Replace the scene with the individuals of a Turtle file (no root is added). A syntax error, an
        unknown type or predicate raises WorldModelError naming the file (and line) and leaves the scene unchanged.
        ``empty_properties`` ({id: {key: type name}}) restores properties without values (journal snapshots);
        ``graph``: the file already parsed with :meth:`read_file` (which needs no lock). Returns the element count."""
        if graph is None:
            graph = self.read_file(path)
        # the records are made from the parsed file without holding the lock for long (each ontology check
        # takes it); only the swap below holds it
        records, relations = self._records_from_graph(graph, os.fspath(path))
        by_id = {rec.id: rec for rec in records}
        for eid, props in (empty_properties or {}).items():
            rec = by_id.get(eid)
            if rec is not None:
                for key, tname in props.items():
                    rec.props.setdefault(key, Property(key, _TYPE_BY_NAME.get(tname, str)))
        for rec in records:
            rec.triples = self._make_triples(rec.id, rec.type, rec.label, rec.props)
        with self.lock:
            self._clear()
            for rec in records:
                self._index_add(rec)
                self._use_number(rec.id)
            for r in relations:
                self._link(*r)
            self._record({"op": "load", "path": os.path.abspath(os.fspath(path))})
            self._notify("reset", [], None, author)
            return len(records)

    def _term_text(self, canon, prefixes) -> str:
        prefix, sep, local = canon.partition(":")
        if sep and prefix in prefixes and _SAFE_LOCAL.fullmatch(local):
            prefixes[prefix] = True
            return canon
        return f"<{self._uri(canon)}>"

    def _literal_text(self, value, dtype, prefixes) -> str:
        prefixes["xsd"] = True
        if dtype is str:
            return json.dumps(value, ensure_ascii=False) + "^^xsd:string"
        if dtype is float:
            return f'"{_float_lexical(value)}"^^xsd:double'
        if dtype is bool:
            return '"true"^^xsd:boolean' if value else '"false"^^xsd:boolean'
        if dtype is int:
            return f'"{int(value)}"^^xsd:integer'
        prefixes["rdf"] = True
        return json.dumps(json.dumps(value), ensure_ascii=False) + "^^rdf:JSON"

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
        prefixes = dict.fromkeys(namespaces, False)
        prefixes["owl"] = prefixes["rdfs"] = True
        blocks = []
        for rec in records:
            lines = [f"{self._term_text(rec.id, prefixes)} a owl:NamedIndividual, "
                     f"{self._term_text(rec.type, prefixes)}",
                     f"    rdfs:label {json.dumps(rec.label, ensure_ascii=False)}"]
            for key, prop in rec.props.items():
                if prop.values:
                    dtype = prop.dataType()
                    texts = dict.fromkeys(self._literal_text(v, dtype, prefixes) for v in prop.values)
                    lines.append(f"    {self._term_text(key, prefixes)} " + ", ".join(texts))
            for pred, dsts in out.get(rec.id, {}).items():
                lines.append(f"    {self._term_text(pred, prefixes)} "
                             + ", ".join(self._term_text(d, prefixes) for d in dsts))
            blocks.append(" ;\n".join(lines) + " .\n")
        head = [f"# {line}" for line in header.splitlines()] if header else []
        head += [f"@prefix {p}: <{namespaces[p]}> ." for p in sorted(prefixes) if prefixes[p] and p in namespaces]
        return "\n".join(head) + "\n\n" + "\n".join(blocks)

    def save(self, path, header: str = "", fsync: bool = True):
        """Write the context to a Turtle file (atomically: a temporary file renamed over it; folders created)."""
        path = os.fspath(path)
        text = self.to_turtle(header)
        folder = os.path.dirname(os.path.abspath(path))
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".turtle", dir=folder)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                if fsync:
                    os.fsync(f.fileno())
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    def empty_properties(self, state=None) -> dict:
        """{id: {key: type name}} of the properties without values (Turtle has no triple for them), of the
        context or of a :meth:`capture` of it."""
        records = state[0] if state is not None else self.capture()[0]
        result = {}
        for rec in records:
            empty = {k: _STORABLE[p.dataType()] for k, p in rec.props.items() if not p.values}
            if empty:
                result[rec.id] = empty
        return result

    # --- journal replay ------------------------------------------------------------------------------------------

    def apply_record(self, entry: dict):
        """Re-apply a change record (as given to ``recorder``) without reasoners, listeners or recording."""
        with self.lock:
            saved = self.recorder, self._listeners, self._reasoners
            self.recorder, self._listeners, self._reasoners = None, [], []
            try:
                self._apply(entry)
            finally:
                self.recorder, self._listeners, self._reasoners = saved

    def _apply(self, entry):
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
                self._use_number(eid)
            else:
                self._replace(old, rec)
            wanted = dict.fromkeys(rels)
            if op == "update" or old is not None:
                for r in self._relations_of(eid):
                    if r not in wanted:
                        self._unlink(*r)
            for s, p, d in wanted:
                if (s in self._records or self._is_ontology_individual(s)) and \
                        (d in self._records or self._is_ontology_individual(d)):
                    self._link(s, p, d)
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
                    self._release_number(rec.id)
        elif op == "rel":
            s, p, d = entry["r"]
            s, p, d = self._canon(s), self._check_predicate(p, "replay"), self._canon(d)
            if entry.get("v", True):
                if s in self._records and (d in self._records or self._is_ontology_individual(d)):
                    self._link(s, p, d)
            else:
                self._unlink(s, p, d)
        elif op == "reset":
            self.reset(entry.get("template", "skiros:blank_scene"))
        elif op == "load":
            self.load(entry["path"])
        else:
            raise WorldModelError(f"unknown journal record {entry!r}")
