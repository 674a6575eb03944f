"""Element ids of a world-model context: ``<type>-<n>`` numbers in the scene, names made from labels elsewhere.

Scene ids are ``<type>-<n>`` with numbers unique across all types (reference §4.3). A new element keeps its own
number when that number is free; otherwise it gets the number after the highest one ever handed out in the
context, so that an id is not reused right after its element was removed (a client still holding the old id
cannot write to the new element by mistake). The highest number survives compactions (``last``).

In other contexts ids come from labels, as in the original's non-scene contexts: ``label``, ``label_1``, ...
(``unknown`` without a label), never a name that exists anywhere in the dataset (an ontology individual such as a
template, or an element of another context). Characters that cannot be part of a name (spaces, ``:``, ``#``,
``<>``...) become ``_``: the label ``blue cup`` gives the id ``skiros:blue_cup`` (the original made an IRI with a
space, which no Turtle reader accepts back).
"""

from __future__ import annotations

import re
from collections.abc import Callable

from skiros2_common.core.world_element import Element

__all__ = ["IdNumbers"]

_NOT_IN_NAMES = re.compile(r"[^\w\-.]")


def id_number(eid: str) -> int:
    """The number of an id ``<type>-<n>`` (-1 when it has none)."""
    return Element(eid=eid).getIdNumber()


class IdNumbers:
    """The id numbers in use in one context (not thread-safe: the store's lock guards it)."""

    def __init__(self):
        self._users: dict[int, int] = {}  # number -> elements holding it (a file may reuse a number across types)
        self._last = -1

    @property
    def last(self) -> int:
        """The highest number handed out or used (-1: none)."""
        return self._last

    def advance_to(self, number: int):
        """Never hand out ``number`` or a lower one again (the highest number of a resumed context)."""
        self._last = max(self._last, int(number))

    def clear(self):
        """Forget the numbers in use; the highest one stays (ids are not reused after a reset or load either)."""
        self._users.clear()

    def use(self, eid: str):
        """Count the number of an id that entered the context (an add, a load, a replay)."""
        n = id_number(eid)
        if n >= 0:
            self._users[n] = self._users.get(n, 0) + 1
            self._last = max(self._last, n)

    def release(self, eid: str):
        """Forget the number of an id that left the context (it is not handed out again, see the module doc)."""
        n = id_number(eid)
        count = self._users.get(n)
        if count is not None:
            if count <= 1:
                del self._users[n]
            else:
                self._users[n] = count - 1

    def is_free(self, number: int) -> bool:
        return number not in self._users

    def new_number(self, desired: int, taken: set) -> int:
        """The number of a new element: ``desired`` if it is >= 0 and free (and not in ``taken``, the numbers of
        the same request), else the next one after the highest ever handed out."""
        if desired >= 0 and desired not in self._users and desired not in taken:
            return desired
        n = self._last + 1
        while n in self._users or n in taken:
            n += 1
        return n

    def commit(self, number: int):
        """Record a number handed out by :meth:`new_number` once its element is stored."""
        self._users[number] = self._users.get(number, 0) + 1
        self._last = max(self._last, number)

    @staticmethod
    def label_id(label: str, exists: Callable[[str], bool], canon: Callable[[str], str]) -> str:
        """An id made from a label (``label``, ``label_1``, ...; ``unknown`` without one) for which ``exists``
        is False; ``canon`` turns a name into its canonical form (and raises for a name that is not valid)."""
        base = _NOT_IN_NAMES.sub("_", label) or "unknown"
        eid, i = canon(base), 0
        while exists(eid):
            i += 1
            eid = canon(f"{base}_{i}")
        return eid
