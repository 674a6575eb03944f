"""Scene files read into a world-model context: the NamedIndividuals of a parsed Turtle file as records.

A file is parsed without the store's lock (:func:`read_scene_file`); :func:`records_from_graph` then turns its
individuals into validated records and relations, still outside the store: an individual needs a type that is a
class of the ontology (of several types, the first known one in sorted order is kept), property values of one
storable type (integers among floats are floats) with finite poses, relation predicates that are object properties
and relation objects that are individuals of the file or of the ontology; the spatial relations form no cycle; a
scene has its root ``skiros:Scene-0``. Anything else raises
:class:`~skiros2_world_model.core.errors.WorldModelError` naming the file and the individual, and nothing is
loaded.
"""

from __future__ import annotations

import math

from rdflib import OWL, RDF, RDFS, Graph, Literal, URIRef

from skiros2_common.core.property import Property
from skiros2_common.core.vocabulary import SCENE_ROOT

from .element_validation import POSE_KEYS, ElementValidator
from .errors import WorldModelError
from .rdf_terms import TYPE_BY_NAME, checked_values, value_of
from .scene_records import SceneRecord
from .turtle_io import TurtleError, parse_turtle

__all__ = ["check_file_acyclic", "read_scene_file", "records_from_graph", "scene_from_graph"]


def read_scene_file(path) -> Graph:
    """Parse a Turtle file. Raises WorldModelError naming the file and line of a syntax error."""
    try:
        return parse_turtle(path)
    except TurtleError as e:
        raise WorldModelError(str(e)) from None


def scene_from_graph(graph: Graph, where: str, check: ElementValidator, scene: bool,
                     empty_properties: dict | None = None) -> tuple[list, list]:
    """The records and relations of a parsed file, checked (``scene``: it must hold the scene root).

    ``empty_properties`` ({id: {key: type name}}) adds properties without values (journal snapshots)."""
    records, relations = records_from_graph(graph, where, check)
    check_file_acyclic(relations, check.spatial_preds(), where)
    by_id = {rec.id: rec for rec in records}
    if scene and SCENE_ROOT not in by_id:
        raise WorldModelError(f"{where}: not a scene: it has no {SCENE_ROOT} (the root every scene hangs from); "
                              "nothing was loaded")
    for eid, props in (empty_properties or {}).items():
        rec = by_id.get(eid)
        if rec is not None:
            for key, tname in props.items():
                rec.props.setdefault(key, Property(key, TYPE_BY_NAME.get(tname, str)))
    return records, relations


def records_from_graph(graph: Graph, where: str, check: ElementValidator) -> tuple[list, list]:
    """Records (without triples) and relations ``(src, pred, dst)`` of the NamedIndividuals of a graph."""
    light = check.ontology.uri2lightstring
    canon = check.names.canon
    subjects = {}
    for s in graph.subjects(RDF.type, OWL.NamedIndividual):
        if isinstance(s, URIRef):
            subjects[s] = canon(light(s), f"{where}: id")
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
                key = canon(light(p), f"{where}: {eid}: property")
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
                pred = check.check_predicate(light(p), f"{where}: {eid}")
                relations.append((eid, pred, canon(light(o), f"{where}: {eid}: object")))
        if not types:
            raise WorldModelError(f"{where}: individual {eid} has no type")
        known = []
        for t in sorted(types):
            try:
                known.append(check.check_type(t, f"{where}: {eid}"))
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
        records.append(SceneRecord(eid, known[0], label if label is not None else "", props))
    ids = set(subjects.values())
    for s, p, d in relations:
        if d not in ids and not check.is_ontology_individual(d):
            raise WorldModelError(f"{where}: relation {s}-{p}-{d}: unknown object {d} (neither an individual of "
                                  "the file nor of the ontology)")
    return records, relations


def check_file_acyclic(relations, spatial: frozenset, where: str):
    """Refuse relations whose spatial ones (predicates in ``spatial``) form a cycle or relate an element to
    itself."""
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
