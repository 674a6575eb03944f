"""The skills of every robot arranged for the skill tree: by robot, then by ontology category.

The skill manager registers each skill type under a class chain ``skiros:Skill > skiros:<Package> >
skiros:<Module> > <type>`` (reference §5.2). :func:`catalog` turns the managers' skill lists and the
ontology's ``subClassOf`` pairs into rows ``SkillEntry(manager, label, type, path)`` where ``path`` is the
category chain below ``skiros:Skill``; levels with a single child are merged into their parent's name
(as the original did), so the tree is not deeper than it needs to be. Skills of the same implementation
name on two robots stay two entries: a row is identified by ``(manager, label)``.

:class:`RecentSkills` is the "recently used" list (most recent first, kept in the settings).
"""

from __future__ import annotations

import dataclasses

__all__ = ["RecentSkills", "SkillEntry", "catalog", "short_name", "skill_matches"]

SKILL_ROOT = "skiros:Skill"


def short_name(uri):
    """``skiros:UtilityPrimitives`` -> ``UtilityPrimitives``."""
    return uri.split(":", 1)[-1].split("#")[-1]


@dataclasses.dataclass(frozen=True)
class SkillEntry:
    manager: str        # e.g. /test_robot
    label: str          # the implementation name, e.g. wait
    type: str           # the description type, e.g. skiros:Wait
    path: tuple         # category names below skiros:Skill, e.g. ("Skiros2StdSkills", "UtilityPrimitives")

    @property
    def key(self):
        return (self.manager, self.label)


def _chain(skill_type, parents):
    """The classes from skiros:Skill (excluded) down to the type's parent."""
    chain, seen, current = [], {skill_type}, parents.get(skill_type)
    while current and current != SKILL_ROOT and current not in seen:
        chain.append(current)
        seen.add(current)
        current = parents.get(current)
    return tuple(short_name(c) for c in reversed(chain))


def catalog(skills_by_manager, parents):
    """The entries of every manager's skills, sorted by manager, category and label.

    Args:
        skills_by_manager: {manager: {label: skill type}}.
        parents: {class: direct super class} (only the chains below skiros:Skill are used).
    """
    entries = [SkillEntry(manager, label, stype, _chain(stype, parents))
               for manager, skills in skills_by_manager.items() for label, stype in skills.items()]
    # merge single-child levels per manager: a category whose only content is one sub-category
    merged = []
    for manager in sorted({e.manager for e in entries}):
        mine = [e for e in entries if e.manager == manager]
        paths = _collapse([e.path for e in mine])
        merged += [dataclasses.replace(e, path=p) for e, p in zip(mine, paths, strict=True)]
    return sorted(merged, key=lambda e: (e.manager, e.path, e.label))


def _collapse(paths):
    """Joins a level with its only sub-level (``A > B`` with nothing else in A becomes ``A/B``)."""
    out = [list(p) for p in paths]
    changed = True
    while changed:
        changed = False
        for depth in range(max((len(p) for p in out), default=0)):
            groups = {}
            for i, p in enumerate(out):
                if len(p) > depth + 1:
                    groups.setdefault(tuple(p[: depth + 1]), []).append(i)
            for prefix, members in groups.items():
                # a category holding no skill of its own and exactly one sub-category
                holds_skill = any(len(p) == depth + 1 and tuple(p) == prefix for p in out)
                subs = {out[i][depth + 1] for i in members}
                if not holds_skill and len(subs) == 1:
                    sub = subs.pop()
                    for i in members:
                        out[i] = out[i][:depth] + [f"{prefix[-1]}/{sub}"] + out[i][depth + 2:]
                    changed = True
                    break
            if changed:
                break
    return [tuple(p) for p in out]


def skill_matches(entry, text):
    """True if the filter text (case-insensitive, every word) is in the label, type, category or robot."""
    words = text.lower().split()
    haystack = " ".join([entry.label, entry.type, entry.manager, *entry.path]).lower()
    return all(w in haystack for w in words)


class RecentSkills:
    """The most recently started skills, ``(manager, label)`` pairs, most recent first."""

    def __init__(self, items=(), limit=10):
        self.limit = limit
        self._items = []
        for item in items:
            if isinstance(item, (list, tuple)) and len(item) == 2 and all(isinstance(x, str) for x in item):
                self._items.append((item[0], item[1]))
        self._items = self._items[:limit]

    def used(self, manager, label):
        key = (manager, label)
        if key in self._items:
            self._items.remove(key)
        self._items.insert(0, key)
        del self._items[self.limit:]

    def __iter__(self):
        return iter(list(self._items))

    def __len__(self):
        return len(self._items)

    def to_list(self):
        return [list(k) for k in self._items]
