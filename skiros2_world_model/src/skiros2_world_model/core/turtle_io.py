"""Turtle files of the world model: parsing with errors that name the file and line, a fast writer for the
individuals of a context, and atomic file replacement.

The writer emits one block per individual (type, label, property values, outgoing relations), with prefixed names
where the local part allows it and full ``<IRI>`` otherwise; strings are escaped as JSON strings, which Turtle
reads back unchanged (every value passed :func:`skiros2_world_model.core.rdf_terms.checked_values`).
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable

from rdflib import Graph

from .rdf_terms import float_lexical

__all__ = ["TurtleError", "parse_turtle", "to_turtle", "write_atomically"]

_SAFE_LOCAL = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")


class TurtleError(Exception):
    """A file or text that is not valid Turtle; the message names where and the line."""


def parse_error_text(exc: Exception) -> str:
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


def parse_turtle(path=None, text: str | None = None, where: str | None = None) -> Graph:
    """Parse a Turtle file (``path``) or text. Raises TurtleError naming ``where`` (default the path) and the line."""
    where = where or os.fspath(path)
    graph = Graph(bind_namespaces="none")
    try:
        if text is not None:
            graph.parse(data=text, format="turtle")
        else:
            if not os.path.isfile(path):
                raise TurtleError(f"{where}: no such file")
            graph.parse(os.fspath(path), format="turtle")
    except TurtleError:
        raise
    except Exception as e:  # rdflib's parsers raise many unrelated types
        raise TurtleError(f"{where}: Turtle syntax error at {parse_error_text(e)}") from None
    return graph


def _literal_text(value, dtype, used) -> str:
    used["xsd"] = True
    if dtype is str:
        return json.dumps(value, ensure_ascii=False) + "^^xsd:string"
    if dtype is float:
        return f'"{float_lexical(value)}"^^xsd:double'
    if dtype is bool:
        return '"true"^^xsd:boolean' if value else '"false"^^xsd:boolean'
    if dtype is int:
        return f'"{int(value)}"^^xsd:integer'
    used["rdf"] = True
    return json.dumps(json.dumps(value), ensure_ascii=False) + "^^rdf:JSON"


def to_turtle(records, out: dict, namespaces: dict, uri_of: Callable[[str], str], header: str = "") -> str:
    """The individuals of a context as Turtle text.

    Args:
        records: objects with ``id``, ``type``, ``label`` and ``props`` ({key: Property}).
        out: {id: {predicate: [object ids]}}, the outgoing relations.
        namespaces: {prefix: namespace} that names may be written with.
        uri_of: the full IRI of a canonical ``prefix:name``.
        header: text written first as comment lines.
    """
    used = dict.fromkeys(namespaces, False)
    used["owl"] = used["rdfs"] = True

    def term(canon):
        prefix, sep, local = canon.partition(":")
        if sep and prefix in used and _SAFE_LOCAL.fullmatch(local):
            used[prefix] = True
            return canon
        return f"<{uri_of(canon)}>"

    blocks = []
    for rec in records:
        lines = [f"{term(rec.id)} a owl:NamedIndividual, {term(rec.type)}",
                 f"    rdfs:label {json.dumps(rec.label, ensure_ascii=False)}"]
        for key, prop in rec.props.items():
            if prop.values:
                dtype = prop.dataType()
                texts = dict.fromkeys(_literal_text(v, dtype, used) for v in prop.values)
                lines.append(f"    {term(key)} " + ", ".join(texts))
        for pred, dsts in out.get(rec.id, {}).items():
            lines.append(f"    {term(pred)} " + ", ".join(term(d) for d in dsts))
        blocks.append(" ;\n".join(lines) + " .\n")
    head = [f"# {line}" for line in header.splitlines()] if header else []
    head += [f"@prefix {p}: <{namespaces[p]}> ." for p in sorted(used) if used[p] and p in namespaces]
    return "\n".join(head) + "\n\n" + "\n".join(blocks)


def write_atomically(path, text: str, fsync: bool = True, mode: int = 0o644):
    """Write a file through a temporary file renamed over it (folders created); ``fsync`` before the rename."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1] or ".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            if fsync:
                os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
