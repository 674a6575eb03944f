"""The RDF terms of the world model: which Python values a property may hold, their literals, and which names
are valid IRIs.

Everything that enters the store passes :func:`check_iri` (ids, types, property keys, predicates) and
:func:`checked_values` (property values), so that what the store holds can always be written as Turtle and read
back unchanged: the snapshot and journal writers never produce what their readers refuse.
"""

from __future__ import annotations

import json
import math
import re

from rdflib import RDF, XSD, Literal

__all__ = ["DATATYPES", "MAX_IRI_LENGTH", "MAX_VALUE_LENGTH", "STORABLE", "TYPE_BY_NAME", "LiteralCache",
           "check_iri", "checked_values", "float_lexical", "value_of"]

STORABLE = {str: "str", float: "float", int: "int", bool: "bool", dict: "dict", list: "list"}
"""The Python types a property value may have, and their names in journal records."""
TYPE_BY_NAME = {name: cls for cls, name in STORABLE.items()}
DATATYPES = {str: XSD.string, float: XSD.double, bool: XSD.boolean, int: XSD.integer, dict: RDF.JSON, list: RDF.JSON}
"""The datatype of the literal of each storable type."""

_INT_TYPES = {XSD.integer, XSD.int, XSD.long, XSD.short, XSD.byte, XSD.nonNegativeInteger, XSD.positiveInteger,
              XSD.negativeInteger, XSD.nonPositiveInteger, XSD.unsignedInt, XSD.unsignedLong, XSD.unsignedShort,
              XSD.unsignedByte}
_FLOAT_TYPES = {XSD.double, XSD.float, XSD.decimal}

MAX_IRI_LENGTH = 2048
"""The longest IRI (id, type, key or predicate) the store accepts."""
MAX_VALUE_LENGTH = 1 << 20
"""The longest text of one property value (a string, or the JSON of a dict or list), in characters."""

# Turtle's IRIREF: no control characters, space, or any of <>"{}|^`\ ; and an absolute IRI has a scheme
_CACHED_LENGTH = 256  # literals of longer texts are made each time, not cached

_IRI_FORBIDDEN = re.compile(r'[\x00-\x20<>"{}|^`\\]')
_IRI_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.\-]*:")


def check_iri(iri: str) -> str | None:
    """Why ``iri`` cannot be stored (and written as Turtle), or None when it is a valid absolute IRI."""
    if len(iri) > MAX_IRI_LENGTH:
        return f"longer than {MAX_IRI_LENGTH} characters"
    bad = _IRI_FORBIDDEN.search(iri)
    if bad:
        return f"contains {bad.group(0)!r}, which no IRI may contain"
    if not _IRI_SCHEME.match(iri):
        return "is not an absolute IRI (no scheme such as http:)"
    if not _encodable(iri):
        return "contains an unpaired surrogate (not valid Unicode text)"
    return None


def _encodable(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def float_lexical(value: float) -> str:
    """The xsd:double lexical form of a float (NaN, INF and -INF included)."""
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "INF" if value > 0 else "-INF"
    return repr(value)


def checked_values(values, dtype) -> list:
    """The values of a property of type ``dtype`` as the store keeps them: converted (int to float for a float
    property), and dicts and lists copied through JSON. Raises ValueError: a value that cannot be stored as
    ``dtype`` or written as Turtle (unpaired surrogates, longer than :data:`MAX_VALUE_LENGTH`)."""
    if dtype is float:
        return [float(v) for v in values]
    if dtype is int:
        return [_int(v) for v in values]
    if dtype is bool:
        for v in values:
            if not isinstance(v, bool):
                raise ValueError(f"{v!r} is not a bool")
        return list(values)
    if dtype is str:
        for v in values:
            if not isinstance(v, str):
                raise ValueError(f"{v!r} is not a str")
            _check_text(v)
        return list(values)
    texts = [json.dumps(list(v) if dtype is list else v, ensure_ascii=False, allow_nan=True) for v in values]
    for text in texts:
        _check_text(text)
    return [json.loads(text) for text in texts]


def _int(v):
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(f"{v!r} is not an int")
    return int(v)


def _check_text(text: str):
    if len(text) > MAX_VALUE_LENGTH:
        raise ValueError(f"a value of {len(text)} characters is longer than the limit of {MAX_VALUE_LENGTH}")
    if not _encodable(text):
        raise ValueError(f"{text[:40]!r} contains an unpaired surrogate (not valid Unicode text)")


def value_of(lit: Literal):
    """The Python value of a literal read from a file (an unknown datatype or a bad lexical form: its text)."""
    dt = lit.datatype
    text = str(lit)
    if dt is None or dt == XSD.string:
        return text
    if dt == XSD.boolean:
        return text.strip().lower() in ("true", "1")
    try:
        if dt in _INT_TYPES:
            return int(text)
        if dt in _FLOAT_TYPES:
            return float(text)
        if dt == RDF.JSON:
            return json.loads(text)
    except ValueError:
        return text
    return text


class LiteralCache:
    """Literals of property values, made once (rdflib's ``Literal()`` costs 3-7 µs); bounded in size."""

    def __init__(self, size: int = 50_000):
        self._size = size
        self._cache: dict = {t: {} for t in STORABLE}

    def literal(self, value, dtype) -> Literal:
        """The literal of a value of a storable type."""
        if dtype is str:
            key = value
        elif dtype is float:
            key = float_lexical(float(value))
        elif dtype is bool:
            key = "true" if value else "false"
        elif dtype is int:
            key = str(int(value))
        else:
            key = json.dumps(value)
        if len(key) > _CACHED_LENGTH:  # long texts are not kept: the cache stays small whatever is stored
            return Literal(key, datatype=DATATYPES[dtype])
        cache = self._cache[dtype]
        lit = cache.get(key)
        if lit is None:
            lit = Literal(key, datatype=DATATYPES[dtype])
            if len(cache) >= self._size:
                cache.clear()
            cache[key] = lit
        return lit
