"""The RDF mirror of a world-model context: its individuals as triples in the context's named graph.

On every change the store writes what changed into one named graph of the ontology's rdflib Dataset, so that
SPARQL over the whole graph and saving to Turtle see the context. The triple mapping (reference §4.3):

- ``(id rdf:type owl:NamedIndividual)``, ``(id rdf:type <type>)``, ``(id rdfs:label "<label>")``;
- one literal per property value (multi-valued properties keep all their values): str ``xsd:string``, float
  ``xsd:double``, int ``xsd:integer``, bool ``xsd:boolean``, dict and list ``rdf:JSON`` (JSON text);
- one triple per relation ``(src pred dst)``.

Writes go to the dataset's store directly (not through the Graph wrapper), which is what keeps a change in the
microseconds. The caller holds the ontology's lock.
"""

from __future__ import annotations

from rdflib import OWL, RDF, RDFS, Literal, URIRef

from .ontology import Ontology
from .rdf_terms import LiteralCache
from .scene_names import SceneNames

__all__ = ["SceneMirror"]


class SceneMirror:
    """The named graph ``context_id`` of the ontology's dataset, written by one store."""

    def __init__(self, ontology: Ontology, context_id: str, names: SceneNames):
        with ontology.lock:
            self.ctx = ontology.graph.graph(URIRef(context_id))  # the named graph (an rdflib Graph)
        self._store = ontology.graph.store
        self._names = names
        self._literals = LiteralCache()

    def triples(self, eid, etype, label, props) -> tuple:
        """The triples of an individual's type, label and property values (names in use), without repeats."""
        known_uri = self._names.known_uri
        s = known_uri(eid)
        triples = [(s, RDF.type, OWL.NamedIndividual), (s, RDF.type, known_uri(etype)), (s, RDFS.label, Literal(label))]
        literal = self._literals.literal
        for key, prop in props.items():
            p = known_uri(key)
            dtype = prop.dataType()
            for v in prop.values:
                triples.append((s, p, literal(v, dtype)))
        return tuple(dict.fromkeys(triples))

    def add(self, triples):
        """Write triples (of :meth:`triples`)."""
        ctx = self.ctx
        self._store.addN((s, p, o, ctx) for s, p, o in triples)

    def replace(self, old, new):
        """Replace the triples ``old`` of an individual by ``new``, writing only those that changed."""
        keep = set(new)
        for t in old:
            if t not in keep:
                self._store.remove(t, self.ctx)
        had = set(old)
        ctx = self.ctx
        self._store.addN((s, p, o, ctx) for s, p, o in new if (s, p, o) not in had)

    def remove_subject(self, eid):
        """Remove every triple whose subject is ``eid`` (its data and outgoing relations)."""
        self._store.remove((self._names.uri(eid), None, None), self.ctx)

    def add_relation(self, s, p, d):
        uri = self._names.uri
        self._store.add((uri(s), uri(p), uri(d)), self.ctx, quoted=False)

    def remove_relation(self, s, p, d):
        uri = self._names.uri
        self._store.remove((uri(s), uri(p), uri(d)), self.ctx)

    def clear(self, ids):
        """Remove every triple of the graph (``ids``: its subjects, removed one by one first: per subject is
        three times faster than one pattern over the context in rdflib)."""
        for eid in ids:
            self.remove_subject(eid)
        self._store.remove((None, None, None), self.ctx)
