"""Unique non-negative integer ids, shared safely between threads (rospy runs each service call on its own thread)."""

import heapq
import threading

__all__ = ["IdGen"]


class IdGen:
    """Hands out unique non-negative integer ids, the lowest free one unless a free id is asked for.

    The generator keeps the set of ids in use, a cursor below which every id is used or was given back, and a
    min-heap of the ids given back below the cursor. :meth:`getId` therefore costs amortised O(log k) (k = ids
    given back) and never scans from 0. All methods are thread-safe.
    """

    def __init__(self):
        """Create an empty generator."""
        self._lock = threading.Lock()
        self._used = set()
        self._freed = []  # min-heap of ids < self._next that were removed (may hold stale entries)
        self._next = 0  # every id below it is either used or in self._freed
        self._last = -1

    def getId(self, desired_id=-1):
        """Reserve and return an id.

        Args:
            desired_id (int): the id wanted; used when it is >= 0 and free.

        Returns:
            int: ``desired_id`` when it is >= 0 and free, else the lowest free id >= 0.
        """
        desired_id = int(desired_id)
        with self._lock:
            if desired_id >= 0 and desired_id not in self._used:
                new_id = desired_id
            else:
                new_id = self._lowest_free()
            self._used.add(new_id)
            if new_id == self._next:
                self._next += 1
            if new_id > self._last:
                self._last = new_id
            return new_id

    def _lowest_free(self):
        while self._freed:
            candidate = heapq.heappop(self._freed)
            if candidate not in self._used:
                return candidate
        while self._next in self._used:
            self._next += 1
        return self._next

    def removeId(self, id):
        """Give an id back so that it can be handed out again; an id not in use is ignored.

        Args:
            id (int): the id to free.
        """
        id = int(id)
        with self._lock:
            if id in self._used:
                self._used.remove(id)
                if id < self._next:
                    heapq.heappush(self._freed, id)

    def hasId(self, id):
        """Return True when ``id`` is in use."""
        with self._lock:
            return id in self._used

    def clear(self):
        """Free every id and forget the highest one handed out."""
        with self._lock:
            self._used.clear()
            self._freed.clear()
            self._next = 0
            self._last = -1

    def getLastId(self):
        """Return the highest id handed out since creation or the last :meth:`clear`, or -1 when none was."""
        with self._lock:
            return self._last

    def __len__(self):
        """Return the number of ids in use."""
        with self._lock:
            return len(self._used)

    def __contains__(self, id):
        """Return True when ``id`` is in use (same as :meth:`hasId`)."""
        return self.hasId(id)
