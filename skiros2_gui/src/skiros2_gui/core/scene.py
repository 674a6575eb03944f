"""The scene as the World Model tab shows it: elements kept in step with ``/wm/monitor``, and their tree.

:class:`SceneModel` holds the elements of a ``get_scene`` answer and applies the monitor's changes while
the snapshot chain holds (each message's ``prev_snapshot_id`` is the id last applied). A gap, a reset
or a change it cannot apply locally asks for a resynchronisation (:meth:`SceneModel.apply` answers
``RESYNC``); the caller fetches the scene again and hands it to :meth:`SceneModel.reset`. Messages that
arrive while the scene is being fetched are put aside and those after the answer's snapshot are applied
on top of it, so nothing is lost and nothing is applied twice.

:func:`scene_tree` places each element under one parent: over a spatial relation (``skiros:contain``,
``skiros:hasA``, ... the sub-properties of ``skiros:spatiallyRelated``), a robot's skills in a "skills"
group under the robot (``skiros:hasSkill``), a skill's parameters and conditions under the skill (the
sub-properties of ``skiros:skillProperty``), anything else reached over a scene property under its
subject.
"""

from __future__ import annotations

import copy
import dataclasses
import threading
import time

from skiros2_common.core.vocabulary import SCENE_ROOT

__all__ = ["APPLIED", "IGNORED", "MonitorEvent", "RESYNC", "SceneModel", "TreePredicates", "scene_tree"]

APPLIED, IGNORED, RESYNC = "applied", "ignored", "resync"
SKILLS_GROUP = "skills"


@dataclasses.dataclass(slots=True)
class MonitorEvent:
    """One ``skiros2_msgs/WmMonitor`` message, decoded (elements as Element objects)."""

    prev_snapshot_id: str
    snapshot_id: str
    action: str
    elements: list
    relations: list          # [(subject, predicate, object)]


@dataclasses.dataclass
class TreePredicates:
    """Which relations make the tree (filled from the ontology; the defaults are skiros.owl's)."""

    spatial: set = dataclasses.field(default_factory=lambda: {"skiros:spatiallyRelated", "skiros:contain",
                                                               "skiros:hasA"})
    skill_parts: set = dataclasses.field(default_factory=lambda: {
        "skiros:skillProperty", "skiros:hasParam", "skiros:hasPreCondition", "skiros:hasHoldCondition",
        "skiros:hasPostCondition"})
    has_skill: str = "skiros:hasSkill"


class SceneModel:
    """Scene elements in step with the monitor (thread-safe; see the module docstring).

    Args:
        wait_for_snapshot: seconds to wait for the messages up to a fetched scene's snapshot before asking
            for another resynchronisation.
    """

    def __init__(self, wait_for_snapshot=3.0, clock=time.monotonic):
        self._lock = threading.RLock()
        self.elements = {}
        self.snapshot_id = None
        self.revision = 0
        self._syncing = False
        self._parked = []
        self._waiting_for = None      # snapshot id the messages must reach before they apply again
        self._waiting_since = 0.0
        self._wait = wait_for_snapshot
        self._clock = clock
        self.resyncs = 0

    @property
    def lock(self):
        return self._lock

    @property
    def in_sync(self):
        with self._lock:
            return self.snapshot_id is not None and not self._syncing and self._waiting_for is None

    def begin_resync(self):
        """The caller starts fetching the scene: messages from now on are put aside."""
        with self._lock:
            if not self._syncing:
                self._syncing = True
                self._parked = []
                self.resyncs += 1

    def reset(self, elements, snapshot_id):
        """Takes a fetched scene at ``snapshot_id``, then the put-aside messages that follow it."""
        with self._lock:
            self.elements = {e.id: e for e in elements}
            self.snapshot_id = snapshot_id
            self.revision += 1
            self._syncing = False
            parked, self._parked = self._parked, []
            self._waiting_for = None
            ids = [m.snapshot_id for m in parked]
            if snapshot_id in ids:
                parked = parked[ids.index(snapshot_id) + 1:]
            elif parked and parked[0].prev_snapshot_id != snapshot_id:
                # the answer is newer than every message put aside: the ones up to it are still on their way
                parked = []
                self._waiting_for = snapshot_id
                self._waiting_since = self._clock()
            for msg in parked:
                if self._apply(msg) == RESYNC:
                    return RESYNC
            return APPLIED

    def fail_resync(self):
        """The fetch failed: the next message (or the caller's retry) asks again."""
        with self._lock:
            self._syncing = False
            self._parked = []
            self.snapshot_id = None

    def apply(self, msg):
        """Applies one MonitorEvent: APPLIED, IGNORED (already in the scene) or RESYNC (fetch the scene)."""
        with self._lock:
            if self._syncing:
                self._parked.append(msg)
                return IGNORED
            if self._waiting_for is not None:
                if msg.snapshot_id == self._waiting_for:
                    self._waiting_for = None
                    return IGNORED
                if msg.action == "reset" or self._clock() - self._waiting_since > self._wait:
                    self._waiting_for = None
                    return RESYNC
                return IGNORED
            return self._apply(msg)

    def _apply(self, msg):
        if self.snapshot_id is None:
            return RESYNC
        if msg.snapshot_id == self.snapshot_id:
            return IGNORED
        if msg.prev_snapshot_id != self.snapshot_id or msg.action not in ("add", "update", "remove"):
            return RESYNC           # a gap, a reset, a recursive removal: fetch the scene
        for e in msg.elements:
            if not e.id:
                continue
            if msg.action == "remove":
                self.elements.pop(e.id, None)
            else:
                self.elements[e.id] = e
        for s, p, o in msg.relations:
            for end in (s, o):
                element = self.elements.get(end)
                if element is None:
                    continue
                element = self.elements[end] = copy.deepcopy(element)   # views may hold the old one
                subj, obj = ("-1" if s == end else s), ("-1" if o == end else o)
                if msg.action == "remove":
                    for r in list(element.getRelations()):
                        if r["type"] == p and _same_end(r["src"], s, end) and _same_end(r["dst"], o, end):
                            element.removeRelation(r)
                elif not any(r["type"] == p and _same_end(r["src"], s, end) and _same_end(r["dst"], o, end)
                             for r in element.getRelations()):
                    element.addRelation(subj, p, obj)
        self.snapshot_id = msg.snapshot_id
        self.revision += 1
        return APPLIED

    def get(self, eid):
        with self._lock:
            return self.elements.get(eid)

    def snapshot(self):
        """``(revision, {id: Element})``: a consistent view (the Element objects are shared: do not change them)."""
        with self._lock:
            return self.revision, dict(self.elements)


def _same_end(value, expected, element_id):
    return value == expected or (value == "-1" and expected == element_id)


def _resolved(relation, eid):
    s, o = relation["src"], relation["dst"]
    return (eid if s == "-1" else s), relation["type"], (eid if o == "-1" else o)


def scene_tree(elements, predicates=None, root=SCENE_ROOT):
    """Places every element under one parent (see the module docstring).

    Args:
        elements: {id: Element}.
        predicates: a :class:`TreePredicates`.

    Returns:
        {id: (parent_id, group)}: ``group`` is ``"skills"`` for a robot's skills, else ``""``; the root and
        elements no relation reaches have parent None (shown at the top level).
    """
    predicates = predicates or TreePredicates()
    candidates = {}              # child -> (rank, parent, group)
    for eid, e in elements.items():
        for r in e.getRelations():
            s, p, o = _resolved(r, eid)
            if s not in elements or o not in elements or s == o:
                continue
            if p in predicates.spatial:
                rank, group = 0, ""
            elif p == predicates.has_skill:
                rank, group = 1, SKILLS_GROUP
            elif p in predicates.skill_parts:
                rank, group = 2, ""
            else:
                rank, group = 3, ""
            best = candidates.get(o)
            if best is None or (rank, s) < (best[0], best[1]):
                candidates[o] = (rank, s, group)
    parents = {eid: (None, "") for eid in elements}
    for child, (_rank, parent, group) in candidates.items():
        if child != root:
            parents[child] = (parent, group)
    # a cycle (a contains b contains a) would hide its elements: cut it below the element nearest the root
    for eid in elements:
        seen = [eid]
        current = parents[eid][0]
        while current is not None:
            if current in seen:
                parents[current] = (None, "")
                break
            seen.append(current)
            current = parents[current][0]
    return parents
