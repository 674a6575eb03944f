"""The world model's advisory lock (``/wm/lock``): an owner, a lease, and no way to deadlock.

A client takes the lock to make a sequence of operations without other clients' changes in between (they are
expected to take the lock too: it is advisory). The lock has an owner (the ROS node that took it); only the owner
releases it; taking it again while holding it renews the lease instead of deadlocking; a lease runs out after
``lease_s`` without renewal, and a lock whose owner is gone (the node died) is free. Waiting for a lock held by
another client is bounded by ``wait_s``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

__all__ = ["AdvisoryLock"]


class AdvisoryLock:
    """Args:
        lease_s: how long the lock stays held without being taken again by its owner.
        wait_s: how long :meth:`acquire` waits for a lock held by another owner.
        owner_alive: ``owner_alive(owner) -> bool``; a lock whose owner is not alive is free (default: always
            alive).
        clock: a monotonic clock (seconds).
    """

    def __init__(self, lease_s: float = 30.0, wait_s: float = 5.0, owner_alive: Callable[[str], bool] | None = None,
                 clock: Callable[[], float] = time.monotonic):
        self.lease_s = lease_s
        self.wait_s = wait_s
        self._alive = owner_alive or (lambda owner: True)
        self._clock = clock
        self._cond = threading.Condition()
        self._owner: str | None = None
        self._expires = 0.0

    @property
    def owner(self) -> str | None:
        """Who holds the lock now (None: free)."""
        with self._cond:
            self._expire()
            return self._owner

    def _expire(self):
        if self._owner is not None and (self._clock() >= self._expires or not self._alive(self._owner)):
            self._owner = None
            self._cond.notify_all()

    def acquire(self, owner: str) -> tuple[bool, str]:
        """Take (or renew) the lock for ``owner``. Returns (True, "") or (False, why) after waiting ``wait_s``."""
        deadline = self._clock() + self.wait_s
        with self._cond:
            while True:
                self._expire()
                if self._owner in (None, owner):
                    renewed = self._owner == owner
                    self._owner, self._expires = owner, self._clock() + self.lease_s
                    return True, ("lease renewed" if renewed else "")
                left = deadline - self._clock()
                if left <= 0:
                    return False, (f"the world model is locked by {self._owner} (its lease ends in "
                                   f"{max(0.0, self._expires - self._clock()):.1f} s); try again later")
                self._cond.wait(min(left, 0.5))  # wake up to notice a lease that ran out or an owner that died

    def release(self, owner: str) -> tuple[bool, str]:
        """Give the lock back. Returns (False, why) when ``owner`` does not hold it."""
        with self._cond:
            self._expire()
            if self._owner is None:
                return False, "Mutex already unlocked."
            if self._owner != owner:
                return False, f"the lock is held by {self._owner}, not by {owner}: only its owner releases it"
            self._owner = None
            self._cond.notify_all()
            return True, ""
