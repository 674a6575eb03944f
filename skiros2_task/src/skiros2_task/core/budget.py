"""The time, size and cancellation bounds of one planning request, before the planner runs.

Parsing a goal, expanding its ``forall`` parts and generating the problem run in the task manager's own process:
a goal such as ``(forall (?a ?b ?c ?d - sumo:Object) ...)`` would otherwise expand for minutes at 100% CPU, deaf to
a cancel, while the next goal waits. Every loop of that work calls :meth:`Budget.count` (for each fact it adds) or
:meth:`Budget.check`; past the limits they raise :class:`BudgetExceeded`, after a cancel :class:`Cancelled`.

.. code-block:: python

    budget = Budget(timeout=10.0, max_facts=100_000, cancelled=threading.Event())
    task = generate_problem(wmi, pdomain, goal, budget=budget)   # BudgetExceeded / Cancelled past the bounds
"""

from __future__ import annotations

import threading
import time

__all__ = ["DEFAULT_MAX_FACTS", "DEFAULT_PROBLEM_TIMEOUT", "MAX_GOAL_DEPTH", "MAX_GOAL_TEXT", "Budget",
           "BudgetExceeded", "Cancelled"]

DEFAULT_PROBLEM_TIMEOUT = 10.0
"""Seconds that goal parsing, expansion and problem generation may take together."""
DEFAULT_MAX_FACTS = 100_000
"""Facts (goal, initial state and complement facts together) a problem may have."""
MAX_GOAL_TEXT = 1_000_000
"""Characters of a goal text."""
MAX_GOAL_DEPTH = 64
"""Nesting depth of a goal's parentheses."""

_CHECK_EVERY = 256  # counts between two clock reads


class Cancelled(Exception):
    """The request was cancelled while its problem was being generated."""


class BudgetExceeded(Exception):
    """The request needs more time or facts than its budget allows; ``kind`` is ``time`` or ``size``."""

    def __init__(self, kind, message):
        super().__init__(message)
        self.kind = kind


class Budget:
    """Bounds of one request: a deadline, a fact count and a cancel flag.

    Args:
        timeout: seconds from construction (None: no deadline).
        max_facts: facts allowed (None: no limit).
        cancelled: an Event another thread sets to cancel (None: cannot be cancelled).
        phase: what is running, for the messages; :meth:`enter` changes it.
    """

    def __init__(self, timeout=DEFAULT_PROBLEM_TIMEOUT, max_facts=DEFAULT_MAX_FACTS, cancelled=None,
                 phase="problem generation"):
        self.timeout = timeout
        self.max_facts = max_facts
        self.cancelled = cancelled if cancelled is not None else threading.Event()
        self.phase = phase
        self.facts = 0
        self._start = time.monotonic()
        self._deadline = None if timeout is None else self._start + float(timeout)
        self._until_check = _CHECK_EVERY

    @classmethod
    def unlimited(cls):
        """A budget without limits (tests, benchmarks, library use without a task manager)."""
        return cls(timeout=None, max_facts=None)

    @property
    def elapsed(self):
        """Seconds since the budget was made."""
        return time.monotonic() - self._start

    def enter(self, phase):
        """Names the phase that runs now (messages say where the budget ran out); checks the budget."""
        self.phase = phase
        self.check()

    def check(self):
        """Raises :class:`Cancelled` after a cancel, :class:`BudgetExceeded` past the deadline."""
        if self.cancelled.is_set():
            raise Cancelled(f"cancelled during {self.phase}")
        if self._deadline is not None and time.monotonic() > self._deadline:
            raise BudgetExceeded("time", f"{self.phase} took longer than its budget of {self.timeout:g} s "
                                         "(task manager parameter ~problem_timeout); the goal or the scene is too "
                                         "large: narrow the forall types or name fewer facts")

    def tick(self):
        """A cheap :meth:`check` for tight loops (reads the clock every few hundred calls)."""
        self._until_check -= 1
        if self._until_check <= 0:
            self._until_check = _CHECK_EVERY
            self.check()

    def count(self, n=1, what="facts"):
        """Adds ``n`` facts; raises :class:`BudgetExceeded` past ``max_facts``."""
        self.facts += n
        if self.max_facts is not None and self.facts > self.max_facts:
            raise BudgetExceeded("size", f"the problem has more than {self.max_facts} {what} during {self.phase} "
                                         "(task manager parameter ~problem_max_facts); narrow the forall types or "
                                         "name fewer facts")
        self.tick()

    def allow(self, n, what):
        """Raises :class:`BudgetExceeded` at once if ``n`` more facts would not fit (``what`` names them)."""
        if self.max_facts is not None and self.facts + n > self.max_facts:
            raise BudgetExceeded("size", f"{what} expands to {n} facts, more than the budget of {self.max_facts} "
                                         "(task manager parameter ~problem_max_facts); narrow the forall types or "
                                         "name fewer facts")
