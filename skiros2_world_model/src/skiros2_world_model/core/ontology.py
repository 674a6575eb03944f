"""The ontology store of the world model: OWL/Turtle files in one rdflib Dataset (one named graph, or context,
per file), their prefixes, the class and property hierarchies, and read-only SPARQL.

The hierarchies are computed once after the ontology changes and answered from dictionaries, never by a closure
or a SPARQL query per question. They are the OWL 2 RL schema rules that derive subsumption (scm-sco, scm-eqc1/2,
scm-spo, scm-eqp1/2, scm-int, scm-uni, scm-hv, scm-svf1/2, scm-avf1/2) applied to the told axioms: for named
terms the same answers as an ``owlrl.OWLRL_Semantics`` closure of the TBox (the tests check it), in milliseconds
instead of about a second. The trivial bounds owl:Thing and owl:Nothing are left out.

rdflib is not thread-safe: every method holds ``lock``; callers that use ``graph`` directly hold it too, and call
``refresh_hierarchy`` after changing schema triples there.
"""

from __future__ import annotations

import itertools
import os
import re
import threading
import time
from collections import OrderedDict, defaultdict
from collections.abc import Iterable

import rdflib.plugins.sparql
from rdflib import OWL, RDF, RDFS, XSD, BNode, Dataset, Graph, Literal, URIRef
from rdflib.namespace import NamespaceManager
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.parser import parseUpdate
from rdflib.plugins.sparql.parserutils import CompValue
from rdflib.term import Node

from .errors import WorldModelError
from .rdf_terms import check_iri

__all__ = ["Ontology", "OntologyError"]

_FORMATS = {".owl": ("xml", "turtle"), ".rdf": ("xml",), ".ttl": ("turtle",), ".turtle": ("turtle",)}
_FORMAT_NAMES = {"xml": "RDF/XML", "turtle": "Turtle"}
_ONTOLOGY_SUFFIXES = (".owl", ".ttl")  # *.turtle files are scenes, never loaded as ontology
_CORE_PREFIXES = {"rdf": str(RDF), "rdfs": str(RDFS), "owl": str(OWL), "xsd": str(XSD),
                  "xml": "http://www.w3.org/XML/1998/namespace"}
_BUILTIN = (str(RDF), str(RDFS), str(OWL), str(XSD))
_GENERATED_PREFIX = re.compile(r"(ns|default)\d*")
_PREFIX_NAME = re.compile(r"[A-Za-z][\w\-.]*")
_SCHEMA_PREDICATES = frozenset({
    RDFS.subClassOf, OWL.equivalentClass, RDFS.subPropertyOf, OWL.equivalentProperty, OWL.intersectionOf,
    OWL.unionOf, OWL.onProperty, OWL.someValuesFrom, OWL.allValuesFrom, OWL.hasValue, OWL.inverseOf, RDFS.range,
    RDF.first, RDF.rest})
_OBJECT_PROPERTY_TYPES = (OWL.ObjectProperty, OWL.TransitiveProperty, OWL.SymmetricProperty, OWL.AsymmetricProperty,
                          OWL.ReflexiveProperty, OWL.IrreflexiveProperty, OWL.InverseFunctionalProperty)
_RESTRICTION_KINDS = (OWL.someValuesFrom, OWL.allValuesFrom, OWL.hasValue)
_QUERY_CACHE_SIZE = 256
_MAX_QUERY_LENGTH = 100_000
_ADD_CHUNK = 5000  # triples added per hold of the lock when a file is loaded

rdflib.plugins.sparql.SPARQL_LOAD_GRAPHS = False  # FROM <...> never reads a file or a URL


class QueryBudget:
    """How long a SPARQL query may run (seconds) and how many rows it may answer."""

    def __init__(self, seconds: float = 2.0, rows: int = 10_000):
        self.seconds = seconds
        self.rows = rows


class _OverBudget(Exception):
    pass


def _outside_the_store(node) -> str | None:
    """What in a query's algebra would reach outside the store (SERVICE, FROM, FROM NAMED), or None."""
    if isinstance(node, CompValue):
        if node.name == "ServiceGraphPattern":
            return "SERVICE (queries see the world model only)"
        if node.name == "DatasetClause":
            return "FROM / FROM NAMED (queries see the world model only; use the context parameter)"
        return next((w for w in map(_outside_the_store, node.values()) if w), None)
    if isinstance(node, (list, tuple)):
        return next((w for w in map(_outside_the_store, node) if w), None)
    return None


class OntologyError(WorldModelError):
    """A bad ontology file, name, prefix or SPARQL query; the message says what was wrong and where."""


class _NoDeadline:
    def __enter__(self):
        pass

    def __exit__(self, *exc):
        return False


class _Dataset(Dataset):
    """An rdflib Dataset that does not warn about its own internal use of ``default_context`` (rdflib 7.6)."""

    @property
    def default_context(self):
        return self._default_context

    @default_context.setter
    def default_context(self, value):
        self._default_context = value


def _is_named(term) -> bool:
    return isinstance(term, URIRef) and not str(term).startswith(_BUILTIN)


def _is_schema(predicate, obj) -> bool:
    """Whether adding or removing a triple with this predicate and object can change the hierarchies."""
    return predicate is None or predicate in _SCHEMA_PREDICATES or (
        predicate == RDF.type and (obj is None or (str(obj).startswith(_BUILTIN) and obj != OWL.NamedIndividual)))


def _closure(edges: dict) -> dict:
    """Reflexive-transitive closure of a graph given as {node: successors}."""
    result = {}
    for start in list(edges):
        seen, stack = {start}, [start]
        while stack:
            for nxt in edges.get(stack.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        result[start] = seen
    return result


def _hierarchies(graph) -> tuple[dict, dict, dict, dict]:
    """Told edges (sub -> super, anonymous classes included) and closures, of classes and of properties."""
    classes, props = defaultdict(set), defaultdict(set)
    for sub, sup in graph.subject_objects(RDFS.subClassOf):  # scm-sco (transitivity: the closure)
        classes[sub].add(sup)
    for one, other in graph.subject_objects(OWL.equivalentClass):  # scm-eqc1
        classes[one].add(other)
        classes[other].add(one)
    for cls, head in graph.subject_objects(OWL.intersectionOf):  # scm-int
        classes[cls].update(graph.items(head))
    for cls, head in graph.subject_objects(OWL.unionOf):  # scm-uni
        for member in graph.items(head):
            classes[member].add(cls)
    for sub, sup in graph.subject_objects(RDFS.subPropertyOf):  # scm-spo
        props[sub].add(sup)
    for one, other in graph.subject_objects(OWL.equivalentProperty):  # scm-eqp1
        props[one].add(other)
        props[other].add(one)
    prop_up = _closure(props)
    restrictions = [(r, p, kind, filler) for r, p in graph.subject_objects(OWL.onProperty)
                    for kind in _RESTRICTION_KINDS for filler in graph.objects(r, kind)]
    edges = defaultdict(set, {k: set(v) for k, v in classes.items()})
    while True:  # scm-hv, scm-svf1/2, scm-avf1/2 relate restrictions; repeat until nothing new
        class_up, added = _closure(edges), []
        for r1, p1, kind, y1 in restrictions:
            for r2, p2, kind2, y2 in restrictions:
                if r1 == r2 or kind != kind2:
                    continue
                sub_prop = p2 in prop_up.get(p1, (p1,))
                pair = None
                if kind == OWL.hasValue:
                    pair = (r1, r2) if y1 == y2 and sub_prop else None
                elif p1 == p2 and y2 in class_up.get(y1, (y1,)):  # scm-svf1, scm-avf1
                    pair = (r1, r2)
                elif y1 == y2 and sub_prop:  # scm-svf2, scm-avf2
                    pair = (r1, r2) if kind == OWL.someValuesFrom else (r2, r1)
                if pair and pair[1] not in class_up.get(pair[0], ()):
                    added.append(pair)
        if not added:
            return classes, class_up, props, prop_up
        for sub, sup in added:
            edges[sub].add(sup)


class _Hierarchy:
    """Sub/super relations between named terms: ``up``/``down`` reflexive-transitive, ``direct_*`` as told."""

    def __init__(self, told: dict, closure: dict):
        self.up = {n: {m for m in above if _is_named(m)} for n, above in closure.items() if _is_named(n)}
        self.direct_up = {n: self._told_above(told, n) for n in self.up}
        self.down, self.direct_down = defaultdict(set), defaultdict(set)
        for source, target in ((self.up, self.down), (self.direct_up, self.direct_down)):
            for node, above in source.items():
                for sup in above:
                    target[sup].add(node)

    @staticmethod
    def _told_above(told: dict, node) -> set:
        """Named terms told to be above ``node``, through anonymous classes (e.g. intersections) in between."""
        found, seen, stack = set(), {node}, [node]
        while stack:
            for nxt in told.get(stack.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    if isinstance(nxt, BNode):
                        stack.append(nxt)
                    elif _is_named(nxt):
                        found.add(nxt)
        return found


def _ontology_prefix(iri: str) -> tuple[str | None, str]:
    """The prefix (last path segment, lower-cased, extension stripped) and namespace of an ontology IRI."""
    prefix = os.path.splitext(iri.rstrip("#/").rsplit("/", 1)[-1])[0].lower()
    return (prefix if _PREFIX_NAME.fullmatch(prefix) else None), (iri if iri.endswith(("#", "/")) else iri + "#")


def _parse_error(exc: Exception) -> str:
    if hasattr(exc, "getLineNumber"):  # xml.sax.SAXParseException
        return f"line {exc.getLineNumber()}: {exc.getMessage()}"
    text = str(exc)
    line, why = re.search(r"at line (\d+)", text), re.search(r"Bad syntax \((.*?)\) at \^", text, re.S)
    if line:  # rdflib's notation3.BadSyntax
        return f"line {line.group(1)}: {why.group(1) if why else text.splitlines()[-1]}"
    return " ".join(text.split())[:500] or type(exc).__name__


_PARSED: dict = {}  # (path, mtime, size) -> parsed Graph: a process that loads a file again does not parse it again
_PARSED_SIZE = 64
_PARSED_MAX_TRIPLES = 20_000


def _parsed_file(path, formats) -> Graph:
    """The file parsed (cached per process while it does not change). Raises OntologyError (file and line)."""
    st = os.stat(path)
    key = (os.path.realpath(path), st.st_mtime_ns, st.st_size)
    parsed = _PARSED.get(key)
    if parsed is not None:
        return parsed
    errors = []
    for fmt in formats:
        candidate = Graph(bind_namespaces="none")
        try:
            candidate.parse(path, format=fmt)
        except Exception as exc:  # rdflib's parsers raise many unrelated types
            errors.append(f"not valid {_FORMAT_NAMES[fmt]} ({_parse_error(exc)})")
            continue
        if len(candidate) <= _PARSED_MAX_TRIPLES:  # large files are not kept twice in memory
            if len(_PARSED) >= _PARSED_SIZE:
                _PARSED.clear()
            _PARSED[key] = candidate
        return candidate
    raise OntologyError(f"{path}: " + "; ".join(errors))


def _n3(term) -> str:
    return "" if term is None else term.n3()


class Ontology:
    """The world model's ontologies in one rdflib Dataset (``graph``), one named graph (context) per file.

    Names are rdflib terms or lightstrings: ``prefix:name``, ``:name`` or ``name`` (default prefix), or a full IRI.
    """

    def __init__(self, default_prefix: str = "skiros"):
        """Args: default_prefix: the prefix of ``:name`` and bare ``name`` lightstrings."""
        self.lock = threading.RLock()
        self.graph = _Dataset(default_union=True)
        self.graph.namespace_manager = NamespaceManager(self.graph, bind_namespaces="core")
        self.default_prefix = default_prefix  # the prefix of ``:name`` and bare ``name``
        self._prefixes = dict(_CORE_PREFIXES)  # prefix -> namespace (aliases allowed)
        self._preferred = {ns: p for p, ns in _CORE_PREFIXES.items()}  # namespace -> the prefix names are written with
        self._queries: OrderedDict = OrderedDict()
        self._answers: dict = {}
        self._classes = self._props = None
        self._datatype_props, self._object_props, self._ranges = set(), set(), {}
        self._dirty = True
        self.budget = QueryBudget()
        """The time and row budget of every :meth:`query`."""

    def namespaces(self) -> dict[str, str]:
        """All bound prefixes (aliases included) and their namespaces."""
        with self.lock:
            return dict(self._prefixes)

    def bind(self, prefix: str, namespace: str, override: bool = True):
        """Bind ``prefix`` to ``namespace``; with override False an existing binding of ``prefix`` is kept.

        Several prefixes may name one namespace (e.g. ``corax`` and ``coraX``); names are written, and SPARQL
        queries read, with the first one bound (or the last one bound with override).
        """
        with self.lock:
            namespace, old = str(namespace), self._prefixes.get(prefix)
            if (old is not None and not override) or (old == namespace and self._preferred.get(namespace) == prefix):
                return
            if old is not None and self._preferred.get(old) == prefix:  # the old namespace loses its prefix
                del self._preferred[old]
            self._prefixes[prefix] = namespace
            if override or namespace not in self._preferred:
                self._preferred[namespace] = prefix
                self.graph.namespace_manager.bind(prefix, namespace, override=True, replace=True)
            self._queries.clear()  # prepared with the old prefixes
            self._answers.clear()

    def lightstring2uri(self, name) -> URIRef:
        """``prefix:name`` -> IRI; ``:x`` or ``x`` -> default prefix; a full IRI (or ``<IRI>``) -> its URIRef;
        rdflib terms are returned as they are. Raises: OntologyError: empty name, unknown prefix, or a name whose
        IRI is not valid (it could not be written as Turtle: spaces, ``<>"{}|^`\\``, control characters...)."""
        if isinstance(name, Node):
            return name
        text = name.strip() if isinstance(name, str) else ""
        if not text:
            raise OntologyError(f"not a name: {name!r}")
        if text.startswith("<") and text.endswith(">"):
            iri = text[1:-1]
        elif "#" in text or "://" in text or text.startswith(("http:", "https:")):
            iri = text
        else:
            prefix, sep, local = text.partition(":")
            prefix, local = (prefix, local) if sep else ("", text)
            namespace = self._prefixes.get(prefix or self.default_prefix)
            if namespace is None:
                what = f"prefix {prefix!r}" if prefix else f"default prefix {self.default_prefix!r}"
                raise OntologyError(f"unknown {what} in {name!r}")
            iri = namespace + local
        why = check_iri(iri)
        if why:
            raise OntologyError(f"{name!r} is not a valid name: its IRI {why}")
        return URIRef(iri)

    def uri2lightstring(self, uri) -> str:
        """IRI -> ``prefix:name`` when its namespace has a prefix, else the IRI; literal -> its Python value as str."""
        if uri is None:
            return ""
        if isinstance(uri, Literal):
            return str(uri.toPython())
        if isinstance(uri, BNode):
            return uri.n3()
        text = str(uri)
        for sep in ("#", "/"):
            cut = text.rfind(sep) + 1
            prefix = self._preferred.get(text[:cut]) if cut else None
            if prefix is not None:
                return f"{prefix}:{text[cut:]}"
        return text

    def load_file(self, path, context_id: str | None = None) -> str:
        """Parse an ontology file into context ``context_id`` (default: the lower-case basename, no extension).

        ``.owl`` is RDF/XML (else Turtle), ``.ttl``/``.turtle`` Turtle. The file is parsed completely before the
        store changes. Binds the prefix of each ``owl:Ontology`` in it and keeps the prefixes it declares where they
        are free. Returns the context id. Raises: OntologyError: unreadable file or syntax error (file and line).
        """
        path = os.fspath(path)
        formats = _FORMATS.get(os.path.splitext(path)[1].lower())
        if formats is None:
            raise OntologyError(f"{path}: not an ontology file (expected .owl, .ttl or .turtle)")
        if not os.path.isfile(path):
            raise OntologyError(f"{path}: no such file")
        parsed = _parsed_file(path, formats)
        context_id = context_id or os.path.splitext(os.path.basename(path))[0].lower()
        with self.lock:
            context = self.graph.graph(URIRef(context_id))
        triples = iter(parsed)
        while True:  # a large file is added in chunks: other clients are served in between
            chunk = list(itertools.islice(triples, _ADD_CHUNK))
            if not chunk:
                break
            with self.lock:
                context.addN((s, p, o, context) for s, p, o in chunk)
                self._dirty = True
        with self.lock:
            for onto in sorted(o for o in parsed.subjects(RDF.type, OWL.Ontology) if isinstance(o, URIRef)):
                prefix, namespace = _ontology_prefix(str(onto))
                if prefix:
                    self.bind(prefix, namespace)
            for prefix, namespace in sorted(parsed.namespaces()):
                if prefix and not _GENERATED_PREFIX.fullmatch(prefix):
                    self.bind(prefix, namespace, override=False)
            self._dirty = True
        return context_id

    def load_directory(self, path) -> list[str]:
        """Load every ``*.owl`` and ``*.ttl`` file below ``path``, recursively, sorted by path (``*.turtle``
        scene files are skipped). Returns the context ids. Raises: OntologyError."""
        path = os.fspath(path)
        if not os.path.isdir(path):
            raise OntologyError(f"{path}: no such directory")
        return [self.load_file(file) for file in sorted(
            os.path.join(root, name) for root, _dirs, names in os.walk(path) for name in names
            if os.path.splitext(name)[1].lower() in _ONTOLOGY_SUFFIXES)]

    def context(self, context_id: str = "") -> Graph:
        """The named graph ``context_id``, created when missing; "" is the default graph."""
        with self.lock:
            return self.graph.default_graph if not context_id else self.graph.graph(URIRef(context_id))

    def contexts(self) -> list[str]:
        """The ids of the named graphs, sorted."""
        with self.lock:
            return sorted(str(g.identifier) for g in self.graph.graphs() if g != self.graph.default_graph)

    def add_triples(self, triples: Iterable, context: str = ""):
        """Add triples to ``context`` ("" = default graph). Terms are rdflib terms, lightstrings (str) or Python
        numbers and booleans (literals)."""
        with self.lock:
            target = self.context(context)
            for triple in triples:
                s, p, o = (self._term(t) for t in triple)
                target.add((s, p, o))
                self._dirty = self._dirty or _is_schema(p, o)

    def remove_triples(self, triples: Iterable, context: str = ""):
        """Remove triples (terms as for add_triples, None a wildcard) from ``context``; "" = from every context."""
        with self.lock:
            target = self.graph if not context else self.context(context)
            for triple in triples:
                s, p, o = (self._term(t) for t in triple)
                target.remove((s, p, o))
                self._dirty = self._dirty or _is_schema(p, o)

    def refresh_hierarchy(self):
        """Recompute the class and property hierarchies (done lazily after every change made through this API)."""
        with self.lock:
            class_told, class_up, prop_told, prop_up = _hierarchies(self.graph)
            self._classes, self._props = _Hierarchy(class_told, class_up), _Hierarchy(prop_told, prop_up)
            declared_dt = set(self.graph.subjects(RDF.type, OWL.DatatypeProperty))
            declared_obj = {s for t in _OBJECT_PROPERTY_TYPES for s in self.graph.subjects(RDF.type, t)}
            declared_obj.update(t for pair in self.graph.subject_objects(OWL.inverseOf) for t in pair)
            up = self._props.up
            self._datatype_props = {p for p in declared_dt | up.keys() if up.get(p, {p}) & declared_dt}
            self._object_props = {p for p in declared_obj | up.keys() if up.get(p, {p}) & declared_obj}
            self._ranges = defaultdict(list)
            for prop, rng in self.graph.subject_objects(RDFS.range):
                self._ranges[prop].append(rng)
            self._answers.clear()
            self._dirty = False

    def sub_classes(self, cls, recursive: bool = True) -> list[str]:
        """``cls`` first, then its sub classes (direct ones if not recursive), equivalent classes included."""
        return self._related("_classes", "down" if recursive else "direct_down", cls)

    def super_classes(self, cls, recursive: bool = True) -> list[str]:
        """``cls`` first, then its super classes (direct ones if not recursive), equivalent classes included."""
        return self._related("_classes", "up" if recursive else "direct_up", cls)

    def sub_properties(self, prop, recursive: bool = True) -> list[str]:
        """``prop`` first, then its sub properties (direct ones if not recursive)."""
        return self._related("_props", "down" if recursive else "direct_down", prop)

    def super_properties(self, prop, recursive: bool = True) -> list[str]:
        """``prop`` first, then its super properties (direct ones if not recursive)."""
        return self._related("_props", "up" if recursive else "direct_up", prop)

    def is_subclass(self, cls, parent) -> bool:
        """Whether ``cls`` is ``parent``, is equivalent to it or is below it."""
        with self.lock:
            self._ensure_hierarchy()
            uri, parent_uri = self.lightstring2uri(cls), self.lightstring2uri(parent)
            return uri == parent_uri or parent_uri in self._classes.up.get(uri, ())

    def individuals(self, cls, recursive: bool = True) -> list[str]:
        """Everything typed ``cls`` (or, if recursive, one of its sub classes) in any context, sorted."""
        with self.lock:
            self._ensure_hierarchy()
            uri = self.lightstring2uri(cls)
            classes = {uri} | (self._classes.down.get(uri, set()) if recursive else set())
            found = {s for c in classes for s in self.graph.subjects(RDF.type, c) if isinstance(s, URIRef)}
            return sorted(self.uri2lightstring(s) for s in found)

    def types(self, individual) -> list[str]:
        """The rdf:types of ``individual`` except owl:NamedIndividual, sorted."""
        with self.lock:
            found = set(self.graph.objects(self.lightstring2uri(individual), RDF.type)) - {OWL.NamedIndividual}
            return sorted(self.uri2lightstring(t) for t in found)

    def datatype(self, prop) -> str | None:
        """The rdfs:range of ``prop`` (else one of a super property) as lightstring, or None."""
        with self.lock:
            self._ensure_hierarchy()
            uri = self.lightstring2uri(prop)
            for current in (uri, *sorted(self._props.up.get(uri, set()) - {uri})):
                if self._ranges.get(current):
                    return self.uri2lightstring(min(self._ranges[current], key=lambda r: (isinstance(r, BNode), r)))
            return None

    def is_datatype_property(self, prop) -> bool:
        """Whether ``prop`` is declared an owl:DatatypeProperty or is below one."""
        with self.lock:
            self._ensure_hierarchy()
            return self.lightstring2uri(prop) in self._datatype_props

    def is_object_property(self, prop) -> bool:
        """Whether ``prop`` is declared an object property (owl:ObjectProperty, owl:TransitiveProperty, ...), is
        an owl:inverseOf one, or is below one."""
        with self.lock:
            self._ensure_hierarchy()
            return self.lightstring2uri(prop) in self._object_props

    def query(self, sparql: str, context: str = "", cut_prefix: bool = True) -> list[str]:
        """Run a read-only SPARQL query (SELECT, ASK, CONSTRUCT, DESCRIBE) on ``context`` ("" = all contexts).

        Each row becomes one string: its terms as ``prefix:name`` (literals as their value) if cut_prefix, else in
        N3 form; in a row of several terms each is followed by a space, as in the original's ontology/query
        service. An unbound variable is an empty term; ASK gives one row, True or False; an unknown context gives
        no rows. Prepared queries are cached.

        A query sees the store only (SERVICE, FROM and FROM NAMED are refused) and runs within :attr:`budget`
        (time and rows): past it, it is stopped and refused, so that it holds the lock for a bounded time.
        Raises: OntologyError: empty query, syntax error, UPDATE, outside the store, over budget, evaluation error.
        """
        if not isinstance(sparql, str) or not sparql.strip():
            raise OntologyError("empty SPARQL query (send a SELECT, ASK, CONSTRUCT or DESCRIBE query)")
        if len(sparql) > _MAX_QUERY_LENGTH:
            raise OntologyError(f"SPARQL query of {len(sparql)} characters (at most {_MAX_QUERY_LENGTH})")
        with self.lock:
            prepared = self._prepared(sparql)
            target = self.graph if not context else next(
                (g for g in self.graph.graphs() if g.identifier == URIRef(context)), None)
            if target is None:
                return []
            budget = self.budget
            try:
                with self._deadline(time.monotonic() + budget.seconds):
                    result = target.query(prepared)
                    if result.type == "ASK":
                        rows = [(Literal(bool(result.askAnswer)),)]
                    else:
                        rows = list(itertools.islice(result, budget.rows + 1))
            except _OverBudget:
                raise OntologyError(f"SPARQL query stopped: it ran longer than its budget of {budget.seconds:g} s "
                                    "(restrict its patterns, or add a LIMIT)") from None
            except Exception as exc:
                raise OntologyError(f"SPARQL query failed: {exc}") from exc
            if len(rows) > budget.rows:
                raise OntologyError(f"SPARQL query stopped: more than {budget.rows} rows (add a LIMIT, or restrict "
                                    "its patterns)")
            write = self.uri2lightstring if cut_prefix else _n3
            return ["".join(write(t) + " " for t in row) if len(row) > 1 else write(row[0]) for row in rows]

    def _deadline(self, deadline):
        """While the context is open, every triple the store hands out checks the deadline (raises _OverBudget):
        a query is stopped wherever rdflib spends its time. Call holding the lock."""
        store = self.graph.store
        plain = store.triples

        def triples(*args, **kwargs):
            if time.monotonic() > deadline:
                raise _OverBudget()
            for n, found in enumerate(plain(*args, **kwargs)):
                if n % 256 == 255 and time.monotonic() > deadline:
                    raise _OverBudget()
                yield found

        class _Restore:
            def __enter__(self):
                store.triples = triples

            def __exit__(self, *exc):
                del store.triples  # back to the class's method
                return False

        if "triples" in vars(store):
            return _NoDeadline()
        return _Restore()

    def warm_up(self):
        """Run one SPARQL query, so that the first client query does not pay rdflib's start-up cost."""
        self.query("SELECT ?c WHERE { ?c a owl:Class . FILTER(isIRI(?c)) } LIMIT 1")

    def _prepared(self, sparql: str):
        prepared = self._queries.get(sparql)
        if prepared is not None:
            self._queries.move_to_end(sparql)
            return prepared
        try:  # rdflib's SPARQL prologue holds one prefix per namespace: queries use the preferred ones
            prepared = prepareQuery(sparql, initNs={p: ns for ns, p in self._preferred.items()})
        except Exception as exc:
            try:
                parseUpdate(sparql)
            except Exception:
                raise OntologyError(f"SPARQL syntax error: {exc}") from exc
            raise OntologyError("SPARQL UPDATE refused: queries are read-only (change the ontology with "
                                "add_triples / remove_triples)") from None
        outside = _outside_the_store(prepared.algebra)
        if outside:
            raise OntologyError(f"SPARQL query refused: it uses {outside}")
        self._queries[sparql] = prepared
        if len(self._queries) > _QUERY_CACHE_SIZE:
            self._queries.popitem(last=False)
        return prepared

    def _related(self, hierarchy: str, relation: str, name) -> list[str]:
        with self.lock:
            self._ensure_hierarchy()
            uri = self.lightstring2uri(name)
            rest = self._answers.get((hierarchy, relation, uri))
            if rest is None:
                table = getattr(getattr(self, hierarchy), relation)
                found = table.get(uri)
                rest = tuple(sorted(self.uri2lightstring(t) for t in found if t != uri)) if found else ()
                if found is not None:  # only known terms are cached: unknown names must not grow the memory
                    self._answers[(hierarchy, relation, uri)] = rest
            return [self.uri2lightstring(uri), *rest]

    def _ensure_hierarchy(self):
        if self._dirty:
            self.refresh_hierarchy()

    def _term(self, value):
        if value is None or isinstance(value, Node):
            return value
        if isinstance(value, str):
            return self.lightstring2uri(value)
        if isinstance(value, (bool, int, float)):
            return Literal(value)
        raise OntologyError(f"not an RDF term: {value!r}")
