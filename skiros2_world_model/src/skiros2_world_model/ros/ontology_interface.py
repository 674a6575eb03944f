"""Client of the world model's ontology services: SPARQL queries, ontology edits, load/save, the lock.

``OntologyInterface`` talks to the world model server through *relative* service names
(``wm/ontology/query``, ``wm/ontology/modify``, ``wm/load_and_save``, ``wm/lock``), so a node
pushed into a namespace finds the world model of that namespace.

Calls go through persistent service proxies (about 0.1-0.2 ms a call instead of 1.2-1.7 ms for a
new connection each time). When the server restarts, the broken connection is detected on the
next call, the proxy is recreated and the call retried once, after waiting (with a timeout) for
the service to come back. Every failure raises :class:`WmException`: a missing service says which
one and what to start; a request the server rejected carries the server's message.
"""

import ast
import os
import re
import sys
import threading
import time

import genpy
import rosgraph
import rospy
from std_srvs.srv import SetBool, SetBoolRequest

import skiros2_common.ros.utils as utils
import skiros2_msgs.srv as srvs
from skiros2_world_model.core.world_model_abstract_interface import WmException

__all__ = ["DEFAULT_WAIT_TIMEOUT", "OntologyInterface", "WmException"]

DEFAULT_WAIT_TIMEOUT = float(os.environ.get("SKIROS2_WM_TIMEOUT", "5.0"))
"""Seconds a client waits for a world model service (at construction, and after a lost connection).
Set the environment variable ``SKIROS2_WM_TIMEOUT`` or pass ``wait_timeout`` to change it."""

START_HINT = ("Start the world model server: `rosrun skiros2_world_model world_model_server_node` "
              "or `roslaunch skiros2 world_model_server.launch`.")

_OWN_FILES = {os.path.abspath(__file__)}
"""Source files of the client modules: skipped when looking for the caller that makes a change."""

_SERVER_ERROR = re.compile(r"responded with an error: (.*)\Z", re.S)
_SERVER_PREFIXES = ("error processing request: ", "service cannot process request: ")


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


def server_message(exc_text):
    """The server's own text in a rospy ServiceException message, or None if the server did not answer."""
    match = _SERVER_ERROR.search(exc_text)
    if match is None:
        return None
    text = match.group(1).strip()
    if text[:2] in ("b'", 'b"'):
        try:
            text = ast.literal_eval(text).decode("utf-8", "replace")
        except (ValueError, SyntaxError):
            pass
    for prefix in _SERVER_PREFIXES:
        if text.startswith(prefix):
            text = text[len(prefix):]
    return text


def master_online():
    """True if the ROS master of this process answers."""
    try:
        return rosgraph.Master("/skiros2_wm_client").is_online()
    except Exception:  # noqa: BLE001 - any failure means: not reachable
        return False


def missing_service_message(resolved_name, waited):
    """The text of the WmException for a service that is not there."""
    if not master_online():
        return (f"No ROS master at {rosgraph.get_master_uri()}, so no world model service {resolved_name}: "
                f"start `roscore` (or `roslaunch skiros2 skiros.launch`). {START_HINT}")
    return f"World model service {resolved_name} is not available (waited {waited:.1f} s). {START_HINT}"


def wait_for_services(names, timeout):
    """Waits until every service of ``names`` answers, ``timeout`` seconds in all.

    Raises:
        WmException: a service did not appear in time (says which one and what to start).
    """
    deadline = time.monotonic() + timeout
    for name in names:
        resolved = rospy.names.resolve_name(name)
        remaining = max(deadline - time.monotonic(), 0.05)
        try:
            rospy.wait_for_service(resolved, remaining)
        except rospy.ROSInterruptException:
            raise
        except rospy.ROSException:
            raise WmException(missing_service_message(resolved, timeout), service=resolved) from None


class _ConnectionLost(Exception):
    """The server did not answer (no connection, broken connection): worth one reconnection."""


class ServiceClient:
    """A service of the world model behind a persistent proxy that reconnects once when the server restarts.

    Args:
        name: service name (relative names resolve in the node's namespace).
        srv_class: the service type.
        timeout: seconds to wait for the service when reconnecting (a callable is read at each use).
        persistent: keep one connection (calls are serialized by a lock); False opens one per call and
            lets calls run in parallel (needed for ``wm/lock``, whose calls block on the server).
        on_reconnect: called (no arguments) when a lost connection is being re-established.
    """

    def __init__(self, name, srv_class, timeout=DEFAULT_WAIT_TIMEOUT, persistent=True, on_reconnect=None):
        self.name = name
        self.resolved_name = rospy.names.resolve_name(name)
        self._class = srv_class
        self._timeout = timeout
        self._persistent = persistent
        self._on_reconnect = on_reconnect
        self._proxy = None
        self._lock = threading.Lock()
        self.reconnections = 0

    @property
    def timeout(self):
        return self._timeout() if callable(self._timeout) else self._timeout

    def wait(self, timeout=None):
        """Waits for the service.

        Raises:
            WmException: not there within the timeout.
        """
        wait_for_services([self.resolved_name], self.timeout if timeout is None else timeout)

    def available(self, timeout=0.5):
        try:
            rospy.wait_for_service(self.resolved_name, timeout)
            return True
        except rospy.ROSInterruptException:
            raise
        except rospy.ROSException:
            return False

    def close(self):
        with self._lock:
            self._drop()

    def _drop(self):
        if self._proxy is not None:
            try:
                self._proxy.close()
            except Exception:  # noqa: BLE001,S110 - a broken transport may fail to close; it is dropped anyway
                pass
            self._proxy = None

    def __call__(self, request):
        """Calls the service with a request message and returns the response.

        Raises:
            WmException: the server rejected the request (its message is carried), or the service is
                not reachable even after waiting for it and reconnecting.
        """
        if not self._persistent:
            return self._call(request, rospy.ServiceProxy(self.resolved_name, self._class), retry=True)
        with self._lock:
            return self._call(request, None, retry=True)

    def _call(self, request, proxy, retry):
        try:
            return self._call_once(request, proxy)
        except _ConnectionLost as lost:
            if not retry:
                raise WmException(f"{self.resolved_name}: the connection to the world model failed ({lost}). "
                                  f"{START_HINT}", service=self.resolved_name) from None
        self.reconnections += 1
        if self._on_reconnect is not None:
            self._on_reconnect()
        self.wait()
        return self._call(request, None if self._persistent else rospy.ServiceProxy(self.resolved_name, self._class),
                          retry=False)

    def _call_once(self, request, proxy):
        if proxy is None:
            if self._proxy is None:
                self._proxy = rospy.ServiceProxy(self.resolved_name, self._class, persistent=True)
            proxy = self._proxy
        try:
            return proxy.call(request)
        except rospy.ServiceException as e:
            text = server_message(str(e))
            if text is None:
                self._drop()
                raise _ConnectionLost(str(e)) from None
            raise WmException(f"{self.resolved_name}: {text}", service=self.resolved_name, server_message=text) from None
        except rospy.ROSInterruptException:
            raise
        except (rospy.exceptions.TransportException, OSError) as e:
            self._drop()
            raise _ConnectionLost(f"{e.__class__.__name__}: {e}") from None
        except (rospy.ROSSerializationException, genpy.SerializationError, TypeError, ValueError, AttributeError) as e:
            # the request itself is malformed; the connection's write buffer may hold part of it
            self._drop()
            raise WmException(f"{self.resolved_name}: the request could not be serialized: {e}",
                              service=self.resolved_name) from None


class OntologyInterface:
    """Client of the world model's ontology: SPARQL queries, class hierarchy, ontology edits, load/save.

    Args:
        author_name: named as the author of every change this client makes (followed by the file and line
            of the caller).
        wait_timeout: seconds to wait for the world model services (default :data:`DEFAULT_WAIT_TIMEOUT`).

    Raises:
        WmException: the world model server is not running (the message says what to start).
    """

    _sub_classes_cache = {}
    _sub_properties_cache = {}
    _hierarchy_lock = threading.Lock()

    def __init__(self, author_name="test", wait_timeout=None):
        self._author_name = author_name
        self._wait_timeout = DEFAULT_WAIT_TIMEOUT if wait_timeout is None else float(wait_timeout)
        self._def_prefix = "skiros"
        self._ontology_query = self._service("wm/ontology/query", srvs.WoQuery)
        self._ontology_modify = self._service("wm/ontology/modify", srvs.WoModify)
        self._load_and_save = self._service("wm/load_and_save", srvs.WoLoadAndSave)
        self._lock_srv = self._service("wm/lock", SetBool, persistent=False)
        wait_for_services(["wm/ontology/modify"], self._wait_timeout)

    # --- plumbing -------------------------------------------------------------------------------
    def _service(self, name, srv_class, persistent=True):
        return ServiceClient(name, srv_class, lambda: self._wait_timeout, persistent, self._on_reconnect)

    def _on_reconnect(self):
        """Hook: a lost connection to the server is being re-established (the server may have restarted)."""

    @property
    def author_name(self):
        return self._author_name

    def _author(self):
        return self._author_name + caller_tag()

    @property
    def wait_timeout(self):
        """Seconds to wait for a service that is not there (settable)."""
        return self._wait_timeout

    @wait_timeout.setter
    def wait_timeout(self, seconds):
        self._wait_timeout = float(seconds)

    # --- connection and lock --------------------------------------------------------------------
    def is_connected(self, timeout=2.0):
        """True if the world model server answers within ``timeout`` seconds (returns at once when it is up)."""
        return self._ontology_modify.available(timeout)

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
    @classmethod
    def _clear_hierarchy_caches(cls):
        with cls._hierarchy_lock:
            cls._sub_classes_cache.clear()
            cls._sub_properties_cache.clear()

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
