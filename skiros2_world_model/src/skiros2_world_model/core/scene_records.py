"""The record of an individual in a world-model context, and its JSON form in journal records.

A :class:`SceneRecord` is the master copy of one individual: id, type, label, properties (``{canonical key:
Property}``) and the mirror triples of these (relations live in the store's indexes, not in the record). A stored
record is never changed, only replaced, so a reader may keep one without holding the lock.

The JSON form is what the journal keeps of a change: properties as ``{key: [type name, values]}`` (type names of
:data:`~skiros2_world_model.core.rdf_terms.STORABLE`), an element as ``{"id", "type", "label", "p", "r"}`` with
its relations as ``[src, pred, dst]`` lists.
"""

from __future__ import annotations

import copy

from skiros2_common.core.property import Property

from .rdf_terms import STORABLE, TYPE_BY_NAME

__all__ = ["SceneRecord", "copy_property", "props_from_json", "props_json", "record_json", "stored_property"]


class SceneRecord:
    """The master copy of one individual (relations live in the indexes)."""

    __slots__ = ("id", "type", "label", "props", "triples")

    def __init__(self, eid, etype, label, props, triples=()):
        self.id = eid
        self.type = etype
        self.label = label
        self.props = props  # {canonical key: Property}, never mutated once stored (copy on write)
        self.triples = triples  # mirror triples of type, label and property values


def copy_property(prop: Property) -> Property:
    """A copy of a stored property that shares nothing with the store (container values are copied too)."""
    new = Property.__new__(Property)
    new.__dict__.update(prop.__dict__)
    if prop._data_type is dict or prop._data_type is list:
        new._values = copy.deepcopy(prop._values)
    else:
        new._values = list(prop._values)
    return new


def stored_property(key: str, dtype: type, values: list) -> Property:
    """A property holding ``values`` as they are (already checked: no conversion)."""
    prop = Property(key, dtype)
    prop._values = values
    return prop


def props_json(props: dict) -> dict:
    """``{key: [type name, values]}`` of a record's properties."""
    return {k: [STORABLE[p.dataType()], p.values] for k, p in props.items()}


def record_json(rec: SceneRecord, relations) -> dict:
    """The journal form of a record with its relations (``(src, pred, dst)`` tuples)."""
    return {"id": rec.id, "type": rec.type, "label": rec.label, "p": props_json(rec.props),
            "r": [list(r) for r in relations]}


def props_from_json(data: dict) -> dict:
    """The properties of a :func:`props_json` form."""
    return {key: stored_property(key, TYPE_BY_NAME[tname], list(values)) for key, (tname, values) in data.items()}
