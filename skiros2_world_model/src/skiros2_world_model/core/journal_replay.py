"""Replaying journal records into a world-model context.

A journal record is what the store handed to its recorder for one change (``op`` ``add``, ``update``, ``props``,
``remove``, ``rel``, ``reset`` or ``load``; the element parts in the form of
:mod:`~skiros2_world_model.core.scene_records`). Replaying it writes the change straight into the store's index
(and mirror), without reasoners, listeners or recording: the record was checked when it was first applied, only
its names and types are checked again (the ontology may have changed since). A relation whose other end does not
exist any more is not restored and is reported instead.
"""

from __future__ import annotations

from collections.abc import Callable

from .element_validation import ElementValidator
from .errors import WorldModelError
from .id_numbers import IdNumbers
from .scene_index import SceneIndex
from .scene_records import SceneRecord, props_from_json

__all__ = ["replay_record"]


def replay_record(entry: dict, index: SceneIndex, check: ElementValidator, ids: IdNumbers,
                  reset: Callable[[str], object], load: Callable[[str], object]) -> list[str]:
    """Apply one journal record to ``index`` (``ids``: its id numbers; ``reset(template)`` and ``load(path)``
    replay those operations). Returns what could not be applied (relations to elements that do not exist).
    Raises WorldModelError: a record that cannot be applied at all."""
    canon, triples = index.names.canon, index.mirror.triples
    lost = []
    op = entry.get("op")
    if op in ("add", "update"):
        data = entry["e"]
        eid = canon(data["id"], "id")
        rec = SceneRecord(eid, check.check_type(data["type"], f"replay {eid}"), data.get("label", ""),
                          props_from_json(data.get("p", {})))
        rec.triples = triples(rec.id, rec.type, rec.label, rec.props)
        rels = []
        for s, p, d in data.get("r", []):
            rels.append((canon(s), check.check_predicate(p, f"replay {eid}"), canon(d)))
        old = index.records.get(eid)
        if old is None:
            index.add(rec)
            ids.use(eid)
        else:
            index.replace(old, rec)
        wanted = dict.fromkeys(rels)
        if op == "update" or old is not None:
            for r in index.relations_of(eid):
                if r not in wanted:
                    index.unlink(*r)
        for s, p, d in wanted:
            if check.exists(s) and check.exists(d):
                index.link(s, p, d)
            else:
                lost.append(f"relation {s} {p} {d}: {d if check.exists(s) else s} is unknown")
    elif op == "props":
        old = index.record(entry["id"])
        rec = SceneRecord(old.id, old.type, entry.get("label", old.label), props_from_json(entry.get("p", {})))
        rec.triples = triples(rec.id, rec.type, rec.label, rec.props)
        index.replace(old, rec)
    elif op == "remove":
        for eid in entry.get("ids", []):
            rec = index.records.get(canon(eid))
            if rec is not None:
                for r in index.relations_of(rec.id):
                    index.unlink(*r, mirror=r[0] != rec.id)
                index.remove(rec)
                ids.release(rec.id)
    elif op == "rel":
        s, p, d = entry["r"]
        s, p, d = canon(s), check.check_predicate(p, "replay"), canon(d)
        if entry.get("v", True):
            if s in index.records and check.exists(d):
                index.link(s, p, d)
            else:
                lost.append(f"relation {s} {p} {d}: {d if s in index.records else s} is unknown")
        else:
            index.unlink(s, p, d)
    elif op == "reset":
        reset(entry.get("template", "skiros:blank_scene"))
    elif op == "load":
        load(entry["path"])
    else:
        raise WorldModelError(f"unknown journal record {entry!r}")
    return lost
