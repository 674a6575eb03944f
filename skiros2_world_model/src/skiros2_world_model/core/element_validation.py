"""The checks an element passes before a world-model context stores it.

What is accepted can always be written as Turtle and read back, and keeps the context consistent: names are
valid IRIs with known prefixes; a type is a class of the ontology and a relation predicate one of its object
properties; a label and the property values pass :func:`~skiros2_world_model.core.rdf_terms.checked_values`
(of a storable type); pose values are finite; a relation involves the element (``"-1"`` or its id at one end) and
its other end exists (in the context, in the same request, or as an individual of the ontology); spatial relations
(sub-properties of ``skiros:spatiallyRelated``) never form a cycle. Each check raises
:class:`~skiros2_world_model.core.errors.WorldModelError` naming what was wrong and where.

What the ontology answered is cached (known classes, known predicates, the spatial predicates) until
:meth:`ElementValidator.ontology_changed`.
"""

from __future__ import annotations

import math

from rdflib import OWL, RDF, RDFS, URIRef

from skiros2_common.core import vocabulary
from skiros2_common.core.world_element import SELF, Element

from .errors import WorldModelError
from .ontology import Ontology, OntologyError
from .rdf_terms import STORABLE, checked_values
from .scene_index import SceneIndex
from .scene_records import stored_property

__all__ = ["POSE_KEYS", "ElementValidator"]

POSE_KEYS = frozenset(vocabulary.POSE_KEYS)
"""Properties whose values must be finite numbers (a NaN pose breaks tf and every geometric reasoner)."""
_SPATIAL = vocabulary.SPATIALLY_RELATED
_OWL_CLASS_LOWER = URIRef(str(OWL) + "class")


class ElementValidator:
    """The checks of one context's store (the caller holds the ontology's lock, or the check takes it).

    Args:
        ontology: the classes and properties names are checked against.
        index: the context's store (its names, and the elements relations may point to).
    """

    def __init__(self, ontology: Ontology, index: SceneIndex):
        self.ontology = ontology
        self.lock = ontology.lock
        self.names = index.names
        self._index = index
        self._known_classes: set = set()
        self._known_preds: set = set()
        self._spatial: frozenset | None = None

    def ontology_changed(self):
        """Forget what the ontology answered."""
        self._known_classes.clear()
        self._known_preds.clear()
        self._spatial = None

    # --- names ----------------------------------------------------------------------------------------------

    def check_type(self, etype, where) -> str:
        """The canonical name of a class of the ontology."""
        canon = self.names.canon(etype, f"{where}: type")
        if canon in self._known_classes:
            return canon
        onto = self.ontology
        with self.lock:
            uri = self.names.uri(canon)
            known = (canon in ("owl:Thing", "rdfs:Resource") or len(onto.super_classes(canon)) > 1
                     or len(onto.sub_classes(canon)) > 1 or (uri, RDF.type, OWL.Class) in onto.graph
                     or (uri, RDF.type, RDFS.Class) in onto.graph
                     or (uri, RDF.type, _OWL_CLASS_LOWER) in onto.graph)
        if not known:
            raise WorldModelError(f"{where}: unknown type {etype!r} (not a class of the ontology)")
        self._known_classes.add(canon)
        self.names.remember(etype, canon)
        return canon

    def check_predicate(self, pred, where) -> str:
        """The canonical name of an object property of the ontology."""
        canon = self.names.canon(pred, f"{where}: predicate")
        if canon in self._known_preds:
            return canon
        if not self.ontology.is_object_property(canon):
            if self.ontology.is_datatype_property(canon):
                raise WorldModelError(f"{where}: {pred!r} is a datatype property, not a relation")
            raise WorldModelError(f"{where}: unknown relation predicate {pred!r} (not an object property of the "
                                  "ontology)")
        self._known_preds.add(canon)
        self.names.remember(pred, canon)
        return canon

    def is_ontology_individual(self, canon) -> bool:
        """Whether ``canon`` is an individual of the dataset outside this context (a template, another context's
        element)."""
        with self.lock:
            if canon in self._index.records:
                return False
            try:
                uri = self.names.uri(canon)
            except OntologyError:
                return False
            return any(True for _ in self.ontology.graph.triples((uri, RDF.type, None)))

    def exists(self, eid) -> bool:
        """Whether a relation may point to ``eid`` (an element of the context or an ontology individual)."""
        return eid in self._index.records or self.is_ontology_individual(eid)

    def spatial_preds(self) -> frozenset:
        """``skiros:spatiallyRelated`` and its sub-properties."""
        if self._spatial is None:
            try:
                self._spatial = frozenset(self.ontology.sub_properties(_SPATIAL))
            except OntologyError:
                self._spatial = frozenset()
        return self._spatial

    # --- element parts ----------------------------------------------------------------------------------------

    @staticmethod
    def label(element, where) -> str:
        """The element's label as a storable string."""
        label = element.label if isinstance(element.label, str) else str(element.label)
        try:
            checked_values([label], str)
        except ValueError as e:
            raise WorldModelError(f"{where}: label: {e}") from None
        return label

    def make_props(self, element, where) -> dict:
        """``{canonical key: Property}`` of the element's properties, values checked (and copied)."""
        props = {}
        canon_of, remember = self.names.canon, self.names.remember
        for prop in element.properties:
            key = canon_of(prop.key, f"{where}: property")
            remember(prop.key, key)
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
            props[key] = stored_property(key, dtype, values)
        return props

    def make_relations(self, element, eid, self_ids, where, pending=()) -> list:
        """The element's relations as (src, pred, dst) with ids (``self_ids``: the names of the element itself;
        ``pending``: ids added by the same request); the other end must exist."""
        records = self._index.records
        canon = self.names.canon
        rels = []
        for r in element.getRelations():
            if not r.get("state", True):
                continue
            src, pred, dst = r.get("src"), r.get("type"), r.get("dst")
            if isinstance(src, Element) or isinstance(dst, Element):
                raise WorldModelError(f"{where}: relation {r.get('type')!r} to an element not in the world model")
            text = f"{src}-{pred}-{dst}"
            p = self.check_predicate(pred, f"{where}: relation {text}")
            s = SELF if src in self_ids else canon(src, f"{where}: relation {text}: subject")
            d = SELF if dst in self_ids else canon(dst, f"{where}: relation {text}: object")
            if s == SELF and d == SELF:
                rels.append((eid, p, eid))
            elif s == SELF:
                if d not in records and d not in pending and not self.is_ontology_individual(d):
                    raise WorldModelError(f"{where}: relation {text}: unknown object {dst!r} (no such element)")
                rels.append((eid, p, d))
            elif d == SELF:
                if s not in records and s not in pending:
                    raise WorldModelError(f"{where}: relation {text}: unknown subject {src!r} (no such element)")
                rels.append((s, p, eid))
            else:
                raise WorldModelError(f"{where}: relation {text} does not involve the element (use \"-1\" for it)")
        return list(dict.fromkeys(rels))

    def check_acyclic(self, rels, where, removed=()):
        """Refuse spatial relations that would make an element contain itself, directly or through others.

        ``rels`` are the relations to add (some may exist already), ``removed`` those that go away in the same
        change."""
        spatial = self.spatial_preds()
        new = [(s, d) for s, p, d in rels if p in spatial]
        if not new:
            return
        extra: dict = {}
        for s, d in new:
            extra.setdefault(s, set()).add(d)
        gone = {(s, d) for s, p, d in removed if p in spatial}
        out = self._index.out
        for s, d in new:
            if s == d:
                raise WorldModelError(f"{where}: {s} cannot be spatially related to itself")
            seen, stack = {d}, [d]
            while stack:  # does s already hang below d?
                current = stack.pop()
                children = set(extra.get(current, ()))
                for p, dsts in out.get(current, {}).items():
                    if p in spatial:
                        children.update(x for x in dsts if (current, x) not in gone)
                if s in children:
                    raise WorldModelError(f"{where}: relation {s} -> {d} would make a cycle of spatial relations "
                                          f"({d} already holds {s}, directly or through other elements)")
                for c in children:
                    if c not in seen:
                        seen.add(c)
                        stack.append(c)
