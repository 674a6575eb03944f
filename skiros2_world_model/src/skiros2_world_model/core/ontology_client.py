"""The transport-independent part of the world model's ontology client: SPARQL queries, the class and property
hierarchies, ontology edits, load/save, the advisory lock.

:class:`OntologyClient` builds the request messages and reads the answers; a subclass gives it the transport:
callables ``request -> response`` (raising :class:`WmException`, with the server's message when it answered) in
``_ontology_query``, ``_ontology_modify``, ``_load_and_save`` and ``_lock_srv``. The ROS transport is
``skiros2_world_model.ros.ontology_interface.OntologyInterface``; the in-process one is
:class:`skiros2_world_model.core.local_world_model_interface.LocalWorldModelInterface`.
"""

import os
import sys
import threading

from std_srvs.srv import SetBoolRequest

import skiros2_common.ros.utils as utils
import skiros2_msgs.srv as srvs

__all__ = ["OntologyClient", "caller_tag", "register_own_file"]

_OWN_FILES = {os.path.abspath(__file__)}
"""Source files of the client modules: skipped when looking for the caller that makes a change."""


def register_own_file(path):
    """Marks a module as part of the client: its frames are skipped when the author of a change is named."""
    _OWN_FILES.add(os.path.abspath(path))


def caller_tag():
    """``"<file>:<line>"`` of the first caller outside the client modules ("" if none)."""
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename) in _OWN_FILES:
        frame = frame.f_back
    if frame is None:
        return ""
    return f"{os.path.basename(frame.f_code.co_filename)}:{frame.f_lineno}"


class OntologyClient:
    """Client of the world model's ontology: SPARQL queries, class hierarchy, ontology edits, load/save.

    Args:
        author_name: named as the author of every change this client makes (followed by the file and line
            of the caller).
    """

    _sub_classes_cache = {}
    _sub_properties_cache = {}
    _hierarchy_lock = threading.Lock()

    def __init__(self, author_name="test"):
        self._author_name = author_name
        self._def_prefix = "skiros"

    @property
    def author_name(self):
        return self._author_name

    def _author(self):
        return self._author_name + caller_tag()

    # --- lock -----------------------------------------------------------------------------------
    def lock(self):
        """Takes the world model's advisory lock (blocks while another client holds it); True on success."""
        return self._lock_srv(SetBoolRequest(data=True)).success

    def unlock(self):
        """Releases the advisory lock; False (with a warning from the server) if it was not locked."""
        return self._lock_srv(SetBoolRequest(data=False)).success

    # --- files ----------------------------------------------------------------------------------
    def load(self, filename="", context="scene"):
        """Loads a file (relative to the server's workspace; "" = its default) into a context; True on success.

        Raises:
            WmException: the server refused (unreadable file, syntax error, path outside the workspace).
        """
        req = srvs.WoLoadAndSaveRequest(action=srvs.WoLoadAndSaveRequest.LOAD, filename=filename, context=context)
        return self._load_and_save(req).ok

    def save(self, filename="", context="scene"):
        """Saves a context to a file (relative to the server's workspace); True on success.

        Raises:
            WmException: the server refused.
        """
        req = srvs.WoLoadAndSaveRequest(action=srvs.WoLoadAndSaveRequest.SAVE, filename=filename, context=context)
        return self._load_and_save(req).ok

    # --- queries --------------------------------------------------------------------------------
    def query_ontology(self, query, cut_prefix=True, context=""):
        """Runs a SPARQL SELECT query.

        Args:
            query: the SPARQL text (the server knows the prefixes of its ontologies).
            cut_prefix: terms as ``prefix:name`` (else in N3 form, ``<iri>``, ``"literal"``).
            context: the graph to query ("" = all).

        Returns:
            list[str]: one string per result row, the row's terms separated by spaces (empty rows dropped).

        Raises:
            WmException: the query is invalid (the server's message says why).
        """
        res = self._ontology_query(srvs.WoQueryRequest(query_string=query, context=context, cut_prefix=cut_prefix))
        return [row.strip() for row in res.answer if row.strip()]

    # --- prefixes -------------------------------------------------------------------------------
    def set_default_prefix(self, prefix):
        """The prefix ``add_prefix`` gives to bare names (default ``skiros``)."""
        self._def_prefix = prefix

    def get_default_prefix(self):
        return self._def_prefix

    def add_prefix(self, uri):
        """A name as a SPARQL term: ``Foo`` and ``:Foo`` get the default prefix, a full IRI gets ``<...>``."""
        if uri.startswith("<") or uri.startswith("?") or uri.startswith('"'):
            return uri
        if "#" in uri or uri.startswith(("http://", "https://", "urn:", "file:")):
            return f"<{uri}>"
        if uri.startswith(":"):
            return f"{self._def_prefix}{uri}"
        if ":" not in uri:
            return f"{self._def_prefix}:{uri}"
        return uri

    def remove_prefix(self, uri):
        """The local name: ``skiros:Foo`` -> ``Foo``, ``<...#Foo>`` -> ``Foo``."""
        uri = uri.strip("<>")
        if "#" in uri:
            return uri.rsplit("#", 1)[1]
        if ":" in uri:
            return uri.split(":", 1)[1]
        return uri

    # --- ontology edits -------------------------------------------------------------------------
    def _modify_ontology(self, statements, context=""):
        res = self._ontology_modify(srvs.WoModifyRequest(author=self._author(), context=context, statements=statements))
        self._clear_hierarchy_caches()
        return res.ok

    def add_class(self, class_uri, parent_uri, context=""):
        """Adds a class under a parent class; True on success.

        Note: the original writes ``rdf:type owl:class`` (lower case, not an OWL term); this writes ``owl:Class``.
        """
        statements = [utils.makeStatementMsg(class_uri, "rdf:type", "owl:Class", True),
                      utils.makeStatementMsg(class_uri, "rdfs:subClassOf", parent_uri, True)]
        return self._modify_ontology(statements, context)

    def add_ontology(self, uri, context=""):
        """Declares ``uri`` an ``owl:Ontology``; True on success."""
        return self._modify_ontology([utils.makeStatementMsg(uri, "rdf:type", "owl:Ontology", True)], context)

    def add_datatype(self, *args, **kwargs):
        raise NotImplementedError("add_datatype is not implemented (as in the original SkiROS2)")

    def add_individual(self, *args, **kwargs):
        raise NotImplementedError("add_individual is not implemented (as in the original SkiROS2); "
                                  "use WorldModelInterface.add_element")

    # --- hierarchy and individuals --------------------------------------------------------------
    def _clear_hierarchy_caches(self):
        with self._hierarchy_lock:
            self._sub_classes_cache.clear()
            self._sub_properties_cache.clear()

    def get_individuals(self, cls, recursive=True):
        """The individuals of a class (and, recursively, of its subclasses)."""
        path = "rdf:type/rdfs:subClassOf*" if recursive else "rdf:type"
        return self.query_ontology(f"SELECT DISTINCT ?x WHERE {{ ?x {path} {self.add_prefix(cls)} . }}")

    def get_type(self, uri):
        """The class of an individual (not owl:NamedIndividual), or None."""
        rows = self.query_ontology(f"SELECT ?x WHERE {{ {self.add_prefix(uri)} rdf:type ?x . "
                                   "FILTER(?x != owl:NamedIndividual) }")
        return rows[0] if rows else None

    def get_types(self, uri):
        """The individuals whose rdf:type is the class ``uri`` (its subclasses not included)."""
        return self.query_ontology(f"SELECT DISTINCT ?x WHERE {{ ?x rdf:type {self.add_prefix(uri)} . }}")

    def get_triples(self, subj=None, pred=None, obj=None):
        """The triples matching a pattern (None is a wildcard).

        Returns:
            list[str]: one ``"subject predicate object"`` string per triple, terms as ``prefix:name``
            (literals as their text).
        """
        terms = [self.add_prefix(t) if t else None for t in (subj, pred, obj)]
        names = ["?s", "?p", "?o"]
        pattern = [t if t else names[i] for i, t in enumerate(terms)]
        variables = [names[i] for i, t in enumerate(terms) if not t]
        if not variables:
            rows = self.query_ontology(f"SELECT ?x WHERE {{ {' '.join(pattern)} . BIND(true AS ?x) }} LIMIT 1")
            return [" ".join(pattern)] if rows else []
        rows = self.query_ontology(f"SELECT {' '.join(variables)} WHERE {{ {' '.join(pattern)} . }}")
        result = []
        for row in rows:
            values = iter(row.split(" ", len(variables) - 1))
            result.append(" ".join(t if t else next(values, "") for t in terms))
        return result

    def get_super_class(self, cls):
        """The direct super class of a class, or None."""
        c = self.add_prefix(cls)
        rows = self.query_ontology(
            f"SELECT ?x WHERE {{ {c} rdfs:subClassOf ?x . FILTER(isIRI(?x) && ?x != {c} && ?x != owl:Thing) "
            f"FILTER NOT EXISTS {{ {c} rdfs:subClassOf ?y . ?y rdfs:subClassOf ?x . "
            f"FILTER(isIRI(?y) && ?y != ?x && ?y != {c}) FILTER NOT EXISTS {{ ?x rdfs:subClassOf ?y }} "
            f"FILTER NOT EXISTS {{ ?y rdfs:subClassOf {c} }} }} }}")
        if not rows:
            rows = self.query_ontology(f"SELECT ?x WHERE {{ {c} rdfs:subClassOf ?x . FILTER(isIRI(?x) && ?x != {c}) }}")
        return rows[0] if rows else None

    def get_sub_classes(self, cls, recursive=True):
        """``cls`` (first) and its subclasses (all, or the direct ones); memoised in the process."""
        return list(self._hierarchy(self._sub_classes_cache, "rdfs:subClassOf", cls, recursive))

    def get_sub_properties(self, prop, recursive=True):
        """``prop`` (first) and its sub-properties (all, or the direct ones); memoised in the process."""
        return list(self._hierarchy(self._sub_properties_cache, "rdfs:subPropertyOf", prop, recursive))

    def _hierarchy(self, cache, relation, term, recursive):
        key = (term, bool(recursive))
        found = cache.get(key)
        if found is not None:
            return found
        t = self.add_prefix(term)
        if recursive:
            query = f"SELECT DISTINCT ?x WHERE {{ ?x {relation}* {t} . FILTER(isIRI(?x) && ?x != owl:Nothing) }}"
        else:
            query = (f"SELECT DISTINCT ?x WHERE {{ ?x {relation} {t} . FILTER(isIRI(?x) && ?x != {t} "
                     f"&& ?x != owl:Nothing && ?x != owl:bottomObjectProperty && ?x != owl:bottomDataProperty) "
                     f"FILTER NOT EXISTS {{ ?x {relation} ?y . ?y {relation} {t} . "
                     f"FILTER(?y != ?x && ?y != {t}) FILTER NOT EXISTS {{ {t} {relation} ?y }} "
                     f"FILTER NOT EXISTS {{ ?y {relation} ?x }} }} }}")
        rows = [r for r in self.query_ontology(query)
                if r not in ("owl:bottomObjectProperty", "owl:bottomDataProperty", "owl:Nothing")]
        result = tuple([term] + [r for r in rows if r != term and r != t])
        with self._hierarchy_lock:
            cache[key] = result
        return result

    def get_datatype(self, prop):
        """The rdfs:range of a datatype property (e.g. ``xsd:float``), or None."""
        rows = self.query_ontology(f"SELECT ?x WHERE {{ {self.add_prefix(prop)} rdfs:range ?x . FILTER(isIRI(?x)) }}")
        preferred = [r for r in rows if r.startswith("xsd:")]
        return (preferred or rows or [None])[0]
