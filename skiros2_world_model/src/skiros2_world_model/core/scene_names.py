"""The names a world-model context uses: their canonical spelling and their URIs, cached while they are in use.

Clients spell a name in several ways (``Foo``, ``:Foo``, ``skiros:Foo``); the store keeps the canonical
lightstring (``skiros:Foo``). Resolving a spelling through the ontology's namespaces costs microseconds, which
matters on every request, so the spellings of names known to be in use (ids, types, predicates, property keys) and
the URIRefs of canonical names are cached. The cache is bounded: when it is full it is flushed, keeping only the
URIs of the context's element ids.
"""

from __future__ import annotations

from collections.abc import Container

from rdflib import URIRef

from skiros2_common.core.world_element import SELF

from .errors import WorldModelError
from .ontology import Ontology, OntologyError

__all__ = ["SceneNames"]

_NAME_CACHE_SIZE = 20_000


class SceneNames:
    """The name cache of one context (not thread-safe: the store's lock guards it).

    Args:
        ontology: resolves prefixes and namespaces.
        ids: the context's element ids (a live container): their URIs survive a flush of the cache.
    """

    def __init__(self, ontology: Ontology, ids: Container[str]):
        self._onto = ontology
        self._ids = ids
        self.names: dict = {}  # spelling -> canonical lightstring, only for names known to be in use (bounded)
        self._uris: dict = {}  # canonical lightstring -> URIRef, same rule

    def canon(self, name, what="name") -> str:
        """The canonical lightstring of a name (``Foo`` and ``:Foo`` -> ``skiros:Foo``). Raises WorldModelError:
        not a name, an unknown prefix, or not a valid IRI."""
        canon = self.names.get(name)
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

    def safe_canon(self, name) -> str | None:
        """:meth:`canon`, or None for what is not a valid name."""
        try:
            return self.canon(name)
        except WorldModelError:
            return None

    def remember(self, name, canon):
        """Cache the spelling of a name in use (an id, a type, a predicate or a property key)."""
        if len(self.names) >= _NAME_CACHE_SIZE:
            self.names.clear()
            self._uris = {r: self._uris[r] for r in self._ids if r in self._uris}
        self.names[name] = canon
        self.names[canon] = canon

    def uri(self, canon) -> URIRef:
        """The URIRef of a canonical name (cached if the name is in use). Raises OntologyError."""
        uri = self._uris.get(canon)
        if uri is None:
            uri = self._onto.lightstring2uri(canon)
            if canon in self.names:
                self._uris[canon] = uri
        return uri

    def known_uri(self, canon) -> URIRef:
        """The URIRef of a name that is in use: cached."""
        uri = self._uris.get(canon)
        if uri is None:
            uri = self._uris[canon] = self._onto.lightstring2uri(canon)
        return uri

    def forget(self, name):
        """Drop a name that is no longer in use (a removed element's id)."""
        self._uris.pop(name, None)
        self.names.pop(name, None)

    def clear(self):
        """Forget every name (the context was emptied, or the ontology changed)."""
        self.names.clear()
        self._uris.clear()
