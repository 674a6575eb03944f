"""One planning request end to end: domain, problem, planner, plan -> task; bounded and cancellable.

The task manager node and the ``plan`` command both run a :class:`PlanningRequest`: it generates the domain from
the skills registered in the world model, the problem from the goal (within a :class:`~skiros2_task.core.budget.
Budget`: time, facts, cancel), plans with the chosen back end (bounded by its timeout and memory cap) and turns
the plan into the skill tree the AssignTask result carries. Answers follow the original (reference §6.4):

- ``CODE_FAILURE`` (1) + the reason: no skill, invalid goal, past the budget, unsolvable, planner timeout or memory
  cap, a plan that cannot become a task;
- ``CODE_NO_SKILLS`` (2) "No skills to execute.": the goal already holds;
- ``CODE_TASK`` (3) + the task JSON.

.. code-block:: python

    request = PlanningRequest(wmi, skills, "(skiros:contain skiros:LargeBox-80 skiros:Product-3)",
                              directory="/home/me/.ros/skiros2_task/requests/...")
    outcome = request.run()        # PlanOutcome; raises Cancelled after request.cancel() from another thread
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

from skiros2_common.core.vocabulary import TaskResult
from skiros2_task.core.budget import DEFAULT_MAX_FACTS, DEFAULT_PROBLEM_TIMEOUT, Budget, BudgetExceeded, Cancelled
from skiros2_task.core.domain import DomainError, PlanningDomain, generate_domain
from skiros2_task.core.goals import GoalError
from skiros2_task.core.plan_to_task import TaskError, plan_to_task
from skiros2_task.core.planner import (
    DEFAULT_MEMORY_LIMIT,
    DEFAULT_PLANNER,
    DEFAULT_TIMEOUT,
    GroundAction,
    PlanningError,
    make_planner,
)
from skiros2_task.core.problem import PlanningTask, generate_problem

__all__ = ["CODE_FAILURE", "CODE_NO_SKILLS", "CODE_TASK", "Cancelled", "PlanOutcome", "PlanningRequest"]

CODE_FAILURE = TaskResult.FAILED
CODE_NO_SKILLS = TaskResult.NOTHING_TO_DO
CODE_TASK = TaskResult.PLAN


@dataclass
class PlanOutcome:
    """The answer to a request.

    Attributes:
        code: ``CODE_FAILURE``, ``CODE_NO_SKILLS`` or ``CODE_TASK``.
        message: the reason (failure), "No skills to execute.", or the task JSON.
        steps: the plan.
        task: the planning task (None when the problem could not be made).
        tree: the plan as a SkillHolder tree (code 3).
        pdomain: the generated domain (its ``skipped`` lists what the planner cannot use).
        directory: the folder of the request's PDDL files (None when none were written).
        reason: a failure's kind (``no_skills``, ``domain``, ``goal``, ``budget``, a ``PlanningError`` reason,
            ``task``), "" otherwise.
        times: seconds per phase (``domain``, ``problem``, ``planning``, ``task``).
    """

    code: int
    message: str
    steps: list[GroundAction] = field(default_factory=list)
    task: PlanningTask | None = None
    tree: object = None
    pdomain: PlanningDomain | None = None
    directory: str | None = None
    reason: str = ""
    times: dict = field(default_factory=dict)


class PlanningRequest:
    """Plans one goal.

    Args:
        wmi: the world model interface.
        skills: skill label -> the SkillHolders of that label on the skill managers (the plan's steps).
        goals: the goal text.
        planner: the back end's name (``pyperplan`` or ``fast-downward``, see :func:`make_planner`).
        timeout, memory_limit: the planner's bounds.
        problem_timeout, max_facts: the budget of goal parsing, expansion and problem generation.
        directory: where the PDDL files are written (None: a temporary folder, removed after a plan).
        skill_elements: the skill individuals to plan with (default: every registered skill).
        on_phase: ``on_phase(text)`` at the start of each phase (progress for the user).
    """

    def __init__(self, wmi, skills, goals, planner=DEFAULT_PLANNER, timeout=DEFAULT_TIMEOUT,
                 memory_limit=DEFAULT_MEMORY_LIMIT, problem_timeout=DEFAULT_PROBLEM_TIMEOUT,
                 max_facts=DEFAULT_MAX_FACTS, directory=None, skill_elements=None, on_phase=None):
        self.wmi = wmi
        self.skills = skills
        self.goals = goals
        self.planner_name = planner
        self.timeout = timeout
        self.memory_limit = memory_limit
        self.problem_timeout = problem_timeout
        self.max_facts = max_facts
        self.directory = directory
        self.skill_elements = skill_elements
        self.on_phase = on_phase or (lambda text: None)
        self._cancelled = threading.Event()
        self._lock = threading.Lock()
        self._planner = None

    def cancel(self):
        """Stops :meth:`run` from any thread (it raises :class:`Cancelled`); also before it started."""
        self._cancelled.set()
        with self._lock:
            if self._planner is not None:
                self._planner.cancel()

    @property
    def cancelled(self):
        return self._cancelled.is_set()

    def _fail(self, outcome, reason, message):
        outcome.code, outcome.reason, outcome.message = CODE_FAILURE, reason, message
        return outcome

    def run(self) -> PlanOutcome:
        """Plans the goal; never raises for a refused goal (the outcome says why).

        Raises:
            Cancelled: :meth:`cancel` was called.
        """
        outcome = PlanOutcome(CODE_FAILURE, "")
        goals = self.goals
        if not self.skills:
            return self._fail(outcome, "no_skills", "Planning failed: no skill manager offers a skill; start a "
                                                    "skill manager with the skills to plan with")
        budget = Budget(self.problem_timeout, self.max_facts, self._cancelled)
        start = time.monotonic()
        self.on_phase("generating the domain")
        try:
            budget.enter("domain generation")
            outcome.pdomain = pdomain = generate_domain(self.wmi, skills=self.skill_elements)
        except DomainError as exc:
            return self._fail(outcome, "domain", f"Planning failed: the domain cannot be generated from the world "
                                                 f"model: {exc}")
        except BudgetExceeded as exc:
            return self._fail(outcome, "budget", f"Planning failed for goal {_short(goals)!r}: {exc}")
        outcome.times["domain"] = time.monotonic() - start
        start = time.monotonic()
        self.on_phase("expanding the goal and generating the problem")
        try:
            outcome.task = task = generate_problem(self.wmi, pdomain, goals, budget=budget)
        except GoalError as exc:
            return self._fail(outcome, "goal", f"Planning failed: invalid goal {_short(goals)!r}: {exc}")
        except BudgetExceeded as exc:
            return self._fail(outcome, "budget", f"Planning failed for goal {_short(goals)!r}: {exc}")
        outcome.times["problem"] = time.monotonic() - start
        try:
            planner = make_planner(self.planner_name, timeout=self.timeout, memory_limit=self.memory_limit,
                                   directory=self.directory)
        except PlanningError as exc:
            return self._fail(outcome, exc.reason, f"Planning failed: {exc}")
        with self._lock:
            self._planner = planner
        if self._cancelled.is_set():
            planner.cancel()
        start = time.monotonic()
        self.on_phase(f"planning ({planner.name}, {len(task.problem.objects)} objects, "
                      f"{len(task.problem.init)} facts)")
        try:
            outcome.steps = steps = planner.plan(task)
        except PlanningError as exc:
            outcome.directory = exc.directory
            if exc.reason == "cancelled":
                raise Cancelled("cancelled during planning") from None
            return self._fail(outcome, exc.reason, f"Planning failed ({exc.reason}) for goal {_short(goals)!r}: {exc}")
        finally:
            with self._lock:
                self._planner = None
            outcome.times["planning"] = time.monotonic() - start
        outcome.directory = planner.last_directory
        if not steps:
            outcome.code, outcome.message = CODE_NO_SKILLS, "No skills to execute."
            return outcome
        start = time.monotonic()
        try:
            outcome.tree, outcome.message = plan_to_task(steps, task, self.skills)
        except TaskError as exc:
            return self._fail(outcome, "task", f"Planning failed: the plan cannot become a task: {exc}")
        outcome.times["task"] = time.monotonic() - start
        outcome.code = CODE_TASK
        return outcome


def _short(text, limit=300):
    text = str(text)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"
