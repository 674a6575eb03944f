"""The pyperplan back end: plans a :class:`PlanningTask` in a bounded child process.

pyperplan runs greedy best-first search with the hFF heuristic (never its default blind search, which
exhausts memory on small pick-and-place problems) in a child process started with ``sys.executable``; the
child caps its address space (``RLIMIT_AS``) and is killed when the timeout expires. The domain and problem
files are written to ``directory`` (default: a fresh temporary folder, removed after a successful plan and
kept for debugging otherwise), never into the source tree.

.. code-block:: python

    planner = PyperplanPlanner(timeout=30.0)
    steps = planner.plan(task)           # [GroundAction("pick", ("cora:Robot-1", "skiros:Product-3", ...)), ...]
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field

from skiros2_task.core.pddl import NameMap, PddlError, domain_to_pddl, problem_to_pddl
from skiros2_task.core.problem import PlanningTask

__all__ = ["DEFAULT_MEMORY_LIMIT", "DEFAULT_PLANNER", "DEFAULT_TIMEOUT", "PLANNERS", "GroundAction", "PlanningError",
           "PyperplanPlanner", "make_planner"]

DEFAULT_TIMEOUT = 30.0
DEFAULT_MEMORY_LIMIT = 2 * 1024 ** 3
DEFAULT_PLANNER = "pyperplan"
_WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_pyperplan_worker.py")


class PlanningError(Exception):
    """Planning failed.

    Attributes:
        reason: ``unsolvable``, ``timeout``, ``memory``, ``parse_error``, ``pddl`` (the model cannot be written),
            ``cancelled`` (:meth:`PyperplanPlanner.cancel`) or ``error``.
        directory: the folder holding the domain and problem files (kept for debugging), or None.
    """

    def __init__(self, reason, message, directory=None):
        super().__init__(message if directory is None else f"{message} (PDDL files in {directory})")
        self.reason = reason
        self.directory = directory


@dataclass(frozen=True)
class GroundAction:
    """A plan step: the action (skill label) and its arguments (world-model ids, in parameter order)."""

    action: str
    args: tuple[str, ...]

    def __str__(self):
        return "(" + " ".join((self.action,) + self.args) + ")"


@dataclass
class PlannerStats:
    """Timings of the last call (seconds): writing the files, the whole child process, and the child's own
    parse/ground/search figures; ``operators`` = grounded operators."""

    write: float = 0.0
    process: float = 0.0
    child: dict = field(default_factory=dict)
    operators: int = 0


class PyperplanPlanner:
    """Plans with pyperplan (greedy best-first, hFF) in a child process.

    Args:
        timeout: seconds before the child is killed.
        memory_limit: the child's address-space cap in bytes (0: none).
        directory: where to write ``domain.pddl`` and ``p01.pddl`` (default: a temporary folder per call).
        python: the interpreter of the child (default ``sys.executable``).
    """

    name = "pyperplan"

    def __init__(self, timeout=DEFAULT_TIMEOUT, memory_limit=DEFAULT_MEMORY_LIMIT, directory=None, python=None):
        self.timeout = timeout
        self.memory_limit = int(memory_limit)
        self.directory = directory
        self.python = python or sys.executable
        self.last_stats = PlannerStats()
        self.last_directory = None
        self._cancel = threading.Event()

    def cancel(self):
        """Stops a running :meth:`plan` from another thread: its child is killed and it raises
        ``PlanningError`` with reason ``cancelled``. Called while no plan runs, it cancels the next call (at
        once); each cancel stops one call."""
        self._cancel.set()

    def write(self, task: PlanningTask, directory: str) -> tuple[str, str, NameMap]:
        """Writes the task's domain and problem files; returns their paths and the name map.

        Raises:
            PlanningError: (reason ``pddl``) the model cannot be written as PDDL.
        """
        names = NameMap()
        try:
            domain_text = domain_to_pddl(task.domain, names)
            problem_text = problem_to_pddl(task.problem, task.domain, names)
        except PddlError as e:
            raise PlanningError("pddl", f"Cannot write the planning task as PDDL: {e}") from None
        os.makedirs(directory, exist_ok=True)
        domain_file = os.path.join(directory, "domain.pddl")
        problem_file = os.path.join(directory, f"{task.problem.name}.pddl")
        with open(domain_file, "w") as f:
            f.write(domain_text)
        with open(problem_file, "w") as f:
            f.write(problem_text)
        return domain_file, problem_file, names

    def plan(self, task: PlanningTask) -> list[GroundAction]:
        """A plan for the task (empty when the goal already holds).

        Raises:
            PlanningError: unsolvable goal, timeout, memory cap reached, a PDDL file pyperplan rejects.
        """
        temporary = self.directory is None
        directory = tempfile.mkdtemp(prefix="skiros2_task_") if temporary else os.path.abspath(self.directory)
        self.last_directory = None if temporary else directory
        stats = self.last_stats = PlannerStats()
        try:
            start = time.perf_counter()
            domain_file, problem_file, names = self.write(task, directory)
            stats.write = time.perf_counter() - start
            answer = self._run(domain_file, problem_file, directory, stats)
            steps = [self._step(s, names, directory) for s in answer["plan"]]
        except BaseException:
            if temporary and not os.listdir(directory):
                shutil.rmtree(directory, ignore_errors=True)
            raise
        if temporary:
            shutil.rmtree(directory, ignore_errors=True)
        return steps

    def plan_files(self, domain_file: str, problem_file: str) -> list[list[str]]:
        """Plans from PDDL files (e.g. kept from a failed call); returns the steps as PDDL tokens.

        Raises:
            PlanningError: as :meth:`plan`; its ``directory`` is the folder of the problem file.
        """
        self.last_stats = PlannerStats()
        directory = os.path.dirname(os.path.abspath(problem_file))
        return self._run(domain_file, problem_file, directory, self.last_stats)["plan"]

    def _run(self, domain_file, problem_file, directory, stats):
        cmd = [self.python, _WORKER, domain_file, problem_file, str(self.memory_limit)]
        start = time.perf_counter()
        child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            out, err = self._wait(child, directory, stats, start)
        except BaseException:
            if child.poll() is None:  # an interrupt: never leave the child behind
                child.kill()
                child.communicate()
            raise
        proc = subprocess.CompletedProcess(cmd, child.returncode, out, err)
        stats.process = time.perf_counter() - start
        answer = None
        for line in reversed(proc.stdout.splitlines()):
            try:
                answer = json.loads(line)
                break
            except ValueError:
                continue
        if answer is None:
            tail = proc.stderr.strip().splitlines()[-3:]
            if "MemoryError" in proc.stderr or proc.returncode in (-9, 137):
                raise PlanningError("memory", f"The planner ran out of memory (cap {self.memory_limit} bytes)",
                                    directory)
            raise PlanningError("error", f"The planner process failed (exit code {proc.returncode}): "
                                         f"{' | '.join(tail) or 'no output'}", directory)
        stats.child = answer.get("times", {})
        stats.operators = answer.get("operators", 0)
        status = answer.get("status")
        if status == "solved":
            return answer
        if status == "unsolvable":
            raise PlanningError("unsolvable", "No plan reaches the goal from the current world state (pyperplan "
                                              "explored the reachable states)", directory)
        if status == "memory":
            raise PlanningError("memory", f"The planner ran out of memory (cap {self.memory_limit} bytes)",
                                directory)
        if status == "parse_error":
            raise PlanningError("parse_error", f"pyperplan rejected the PDDL files: {answer.get('message')}",
                                directory)
        raise PlanningError("error", f"The planner failed: {answer.get('message')}", directory)

    def _wait(self, child, directory, stats, start):
        """The child's (stdout, stderr); kills it at the timeout or on :meth:`cancel`."""
        deadline = time.monotonic() + self.timeout
        while True:
            if self._cancel.is_set():
                child.kill()
                child.communicate()
                self._cancel.clear()
                stats.process = time.perf_counter() - start
                raise PlanningError("cancelled", "Planning was cancelled", directory)
            try:
                out, err = child.communicate(timeout=max(0.0, min(0.1, deadline - time.monotonic())))
                return out, err
            except subprocess.TimeoutExpired:
                if time.monotonic() < deadline:
                    continue
                child.kill()
                child.communicate()
                stats.process = time.perf_counter() - start
                raise PlanningError("timeout", f"Planning timed out after {self.timeout:g} s (pyperplan, greedy "
                                               "best-first with hFF); the problem may be too large",
                                    directory) from None

    @staticmethod
    def _step(tokens, names, directory):
        try:
            return GroundAction(names.original(tokens[0]), tuple(names.original(t) for t in tokens[1:]))
        except (KeyError, IndexError) as e:
            raise PlanningError("error", f"The plan has a step that is not in the task: {tokens} ({e})",
                                directory) from None


PLANNERS = {"pyperplan": PyperplanPlanner}
"""The planner back ends by name."""


def make_planner(name=DEFAULT_PLANNER, **kwargs):
    """The planner back end called ``name`` (``pyperplan``, ``fast-downward``), made with ``kwargs``.

    Raises:
        PlanningError: (reason ``planner``) an unknown name, or a back end that is not installed.
    """
    cls = PLANNERS.get(str(name).strip().lower())
    if cls is None:
        raise PlanningError("planner", f"Unknown planner '{name}'; the planners are: {', '.join(sorted(PLANNERS))}")
    return cls(**kwargs)
