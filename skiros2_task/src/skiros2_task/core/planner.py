"""The planner back ends: plan a :class:`PlanningTask` in a bounded child process.

- ``pyperplan`` (default, :class:`PyperplanPlanner`): greedy best-first search with the hFF heuristic (never
  pyperplan's default blind search, which exhausts memory on small pick-and-place problems);
- ``fast-downward`` (optional, :class:`FastDownwardPlanner`): Fast Downward's ``lama-first`` from the PyPI
  package ``up-fast-downward`` when it is installed.

Both run as a child process group started with ``sys.executable``, its address space capped (``RLIMIT_AS``),
killed at the timeout or on :meth:`~ChildProcessPlanner.cancel`. The domain and problem files are written to
``directory`` (default: a fresh temporary folder, removed after a successful plan and kept for debugging
otherwise), never into the source tree.

.. code-block:: python

    planner = make_planner("pyperplan", timeout=30.0)
    steps = planner.plan(task)           # [GroundAction("pick", ("cora:Robot-1", "skiros:Product-3", ...)), ...]
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field

from skiros2_task.core.pddl import NameMap, PddlError, domain_to_pddl, problem_to_pddl
from skiros2_task.core.problem import PlanningTask

__all__ = ["DEFAULT_MEMORY_LIMIT", "DEFAULT_PLANNER", "DEFAULT_TIMEOUT", "PLANNERS", "ChildProcessPlanner",
           "FastDownwardPlanner", "GroundAction", "PlanningError", "PyperplanPlanner", "fast_downward_driver",
           "make_planner"]

DEFAULT_TIMEOUT = 30.0
DEFAULT_MEMORY_LIMIT = 2 * 1024 ** 3
DEFAULT_PLANNER = "pyperplan"
_LIMIT_AND_EXEC = ("import os, resource, sys\n"
                   "m = int(sys.argv[1])\n"
                   "if m > 0: resource.setrlimit(resource.RLIMIT_AS, (m, m))\n"
                   "os.execv(sys.argv[2], sys.argv[2:])\n")
_WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_pyperplan_worker.py")


def _group_peak_memory(pgid):
    """The largest peak address-space size (``VmPeak``, bytes) of the processes in process group ``pgid``: a
    planner that reached its ``RLIMIT_AS`` cap may go on failing allocations, not exit (Fast Downward's translator
    does, about one run in ten), so at its timeout this tells a memory failure from a slow search."""
    peak = 0
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            if os.getpgid(int(entry)) != pgid:
                continue
            with open(f"/proc/{entry}/status") as f:
                for line in f:
                    if line.startswith("VmPeak:"):
                        peak = max(peak, int(line.split()[1]) * 1024)
                        break
        except (OSError, ValueError):
            continue  # gone meanwhile, or not ours to read
    return peak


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


class ChildProcessPlanner:
    """The common part of the back ends: the PDDL files, a bounded child process, cancellation.

    The child (and whatever it starts) runs in its own process group with its address space capped
    (``RLIMIT_AS``); at the timeout or on :meth:`cancel` the whole group is killed.

    Args:
        timeout: seconds before the child is killed.
        memory_limit: the child's address-space cap in bytes (0: none).
        directory: where to write ``domain.pddl`` and ``p01.pddl`` (default: a temporary folder per call).
        python: the interpreter of the child (default ``sys.executable``).
    """

    name = ""
    search = ""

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
            PlanningError: unsolvable goal, timeout, memory cap reached, a PDDL file the planner rejects.
        """
        temporary = self.directory is None
        directory = tempfile.mkdtemp(prefix="skiros2_task_") if temporary else os.path.abspath(self.directory)
        self.last_directory = None if temporary else directory
        stats = self.last_stats = PlannerStats()
        try:
            start = time.perf_counter()
            domain_file, problem_file, names = self.write(task, directory)
            stats.write = time.perf_counter() - start
            steps = [self._step(s, names, directory) for s in self._run(domain_file, problem_file, directory, stats)]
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
        return self._run(domain_file, problem_file, directory, self.last_stats)

    # --- the back end's part --------------------------------------------------------------------
    def _command(self, domain_file, problem_file, directory):
        """The child's command line."""
        raise NotImplementedError

    def _answer(self, proc, directory, stats):
        """The plan (lists of PDDL tokens) from the finished child; raises PlanningError."""
        raise NotImplementedError

    def _memory_error(self, directory):
        return PlanningError("memory", f"The planner ran out of memory (cap {self.memory_limit} bytes)", directory)

    # --- the child process ----------------------------------------------------------------------
    def _run(self, domain_file, problem_file, directory, stats):
        # the cap is set by a small launcher that then execs the command (no preexec_fn: the task manager has
        # threads, and a fork running Python code in a threaded process can deadlock)
        cmd = [self.python, "-c", _LIMIT_AND_EXEC, str(self.memory_limit),
               *self._command(domain_file, problem_file, directory)]
        start = time.perf_counter()
        child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=directory,
                                 start_new_session=True)
        try:
            out, err = self._wait(child, directory, stats, start)
        except BaseException:
            if child.poll() is None:  # an interrupt: never leave the child behind
                self._kill(child)
            raise
        stats.process = time.perf_counter() - start
        return self._answer(subprocess.CompletedProcess(cmd, child.returncode, out, err), directory, stats)

    @staticmethod
    def _kill(child):
        """Kills the child and everything it started (its process group)."""
        try:
            os.killpg(child.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            child.kill()
        child.communicate()

    def _wait(self, child, directory, stats, start):
        """The child's (stdout, stderr); kills it at the timeout or on :meth:`cancel`."""
        deadline = time.monotonic() + self.timeout
        while True:
            if self._cancel.is_set():
                self._kill(child)
                self._cancel.clear()
                stats.process = time.perf_counter() - start
                raise PlanningError("cancelled", "Planning was cancelled", directory)
            try:
                out, err = child.communicate(timeout=max(0.0, min(0.1, deadline - time.monotonic())))
                return out, err
            except subprocess.TimeoutExpired:
                if time.monotonic() < deadline:
                    continue
                at_cap = self.memory_limit > 0 and _group_peak_memory(child.pid) >= 0.97 * self.memory_limit
                self._kill(child)
                stats.process = time.perf_counter() - start
                if at_cap:  # it reached the cap and went on failing allocations until the timeout
                    raise self._memory_error(directory) from None
                raise PlanningError("timeout", f"Planning timed out after {self.timeout:g} s ({self.name}, "
                                               f"{self.search}); the problem may be too large",
                                    directory) from None

    @staticmethod
    def _step(tokens, names, directory):
        try:
            return GroundAction(names.original(tokens[0]), tuple(names.original(t) for t in tokens[1:]))
        except (KeyError, IndexError) as e:
            raise PlanningError("error", f"The plan has a step that is not in the task: {tokens} ({e})",
                                directory) from None


class PyperplanPlanner(ChildProcessPlanner):
    """Plans with pyperplan (greedy best-first, hFF) in a child process (the default back end)."""

    name = "pyperplan"
    search = "greedy best-first with hFF"

    def _command(self, domain_file, problem_file, directory):
        return [self.python, _WORKER, domain_file, problem_file, "0"]  # the cap is set before the child starts

    def _answer(self, proc, directory, stats):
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
                raise self._memory_error(directory)
            raise PlanningError("error", f"The planner process failed (exit code {proc.returncode}): "
                                         f"{' | '.join(tail) or 'no output'}", directory)
        stats.child = answer.get("times", {})
        stats.operators = answer.get("operators", 0)
        status = answer.get("status")
        if status == "solved":
            return answer["plan"]
        if status == "unsolvable":
            raise PlanningError("unsolvable", "No plan reaches the goal from the current world state (pyperplan "
                                              "explored the reachable states)", directory)
        if status == "memory":
            raise self._memory_error(directory)
        if status == "parse_error":
            raise PlanningError("parse_error", f"pyperplan rejected the PDDL files: {answer.get('message')}",
                                directory)
        raise PlanningError("error", f"The planner failed: {answer.get('message')}", directory)


def fast_downward_driver():
    """The path of Fast Downward's driver (``fast-downward.py``) of the ``up-fast-downward`` package, or None when
    it is not installed (found without importing the package, which would need unified_planning)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        return None
    for folder in spec.submodule_search_locations:
        driver = os.path.join(folder, "downward", "fast-downward.py")
        if os.path.isfile(driver):
            return driver
    return None


_FD_UNSOLVABLE = {10, 11, 12}
_FD_MEMORY = {20, 22, 24}
_FD_INPUT = {30, 31, 33, 34, 36, 37}
_FD_MEMORY_SIGNS = ("MemoryError", "failed to map segment", "std::bad_alloc", "Memory limit has been reached")


class FastDownwardPlanner(ChildProcessPlanner):
    """Plans with Fast Downward (``lama-first``: lazy greedy search with the FF and landmark heuristics) from the
    PyPI package ``up-fast-downward`` (GPLv3, ~200 MB; its bundled translator and ``downward`` binary), in a child
    process group bounded like pyperplan's. Install it with ``pip install -r
    skiros2/skiros2/requirements-planners.txt`` (``setup.sh --planners``).

    Raises:
        PlanningError: (reason ``planner``) the package is not installed.
    """

    name = "fast-downward"
    search = "lama-first"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.driver = fast_downward_driver()
        if self.driver is None:
            raise PlanningError("planner", "The planner fast-downward is not installed: install the optional "
                                           "planners with `pip install -r skiros2/skiros2/requirements-planners.txt` "
                                           "(or `skiros2/skiros2/scripts/setup.sh --planners`), or use planner "
                                           "pyperplan")

    def _command(self, domain_file, problem_file, directory):
        return [self.python, self.driver, "--plan-file", os.path.join(directory, "fd_plan"), "--alias",
                "lama-first", domain_file, problem_file]

    def _answer(self, proc, directory, stats):
        code = proc.returncode
        plan_file = os.path.join(directory, "fd_plan")
        for line in proc.stdout.splitlines():
            for key, label in (("Translator time:", "translate"), ("Search time:", "search"),
                               ("Total time:", "total")):
                if key in line:
                    try:
                        stats.child[label] = float(line.split(key, 1)[1].strip().rstrip("s"))
                    except ValueError:
                        pass
            if "Translator operators:" in line:
                try:
                    stats.operators = int(line.split("Translator operators:", 1)[1].split()[0])
                except (ValueError, IndexError):
                    pass
        if code in (0, 1, 2, 3) and os.path.isfile(plan_file):
            with open(plan_file) as f:
                return [line.strip().strip("()").split() for line in f
                        if line.strip().startswith("(")]
        if code in _FD_UNSOLVABLE:
            raise PlanningError("unsolvable", "No plan reaches the goal from the current world state (Fast Downward "
                                              f"proved it, exit code {code})", directory)
        text = proc.stdout + proc.stderr
        if code in _FD_MEMORY or code in (-9, 137) or any(m in text for m in _FD_MEMORY_SIGNS):
            raise self._memory_error(directory)
        tail = " | ".join((proc.stderr.strip() or proc.stdout.strip()).splitlines()[-3:]) or "no output"
        if code in _FD_INPUT:
            raise PlanningError("parse_error", f"Fast Downward rejected the PDDL files (exit code {code}): {tail}",
                                directory)
        raise PlanningError("error", f"Fast Downward failed (exit code {code}): {tail}", directory)


PLANNERS = {"pyperplan": PyperplanPlanner, "fast-downward": FastDownwardPlanner}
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
