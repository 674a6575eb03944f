"""The planning process started by :mod:`skiros2_task.core.planner` (run as a script, imports only pyperplan).

Usage: ``python3 _pyperplan_worker.py DOMAIN PROBLEM MEMORY_BYTES``. Caps its address space, parses and
grounds the task with pyperplan, runs greedy best-first search with hFF and prints one JSON object on stdout:
``{"status": "solved", "plan": [[action, arg, ...], ...], "times": {...}}``, or ``"unsolvable"``,
``"parse_error"`` / ``"memory"`` / ``"error"`` with a ``message``.
"""

import json
import logging
import resource
import sys
import time


def _answer(data):
    sys.stdout.write(json.dumps(data) + "\n")
    sys.stdout.flush()


def main(argv):
    domain_file, problem_file, memory = argv[1], argv[2], int(argv[3])
    if memory > 0:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr)
    from pyperplan import grounding, search
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.pddl.parser import Parser

    times = {}
    try:
        start = time.perf_counter()
        try:
            parser = Parser(domain_file, problem_file)
            problem = parser.parse_problem(parser.parse_domain())
        except (Exception, SystemExit) as e:  # pyperplan's parser raises ValueError, SemanticError, ParseError
            _answer({"status": "parse_error", "message": f"{type(e).__name__}: {e}"})
            return 0
        times["parse"] = time.perf_counter() - start
        start = time.perf_counter()
        task = grounding.ground(problem)
        times["ground"] = time.perf_counter() - start
        start = time.perf_counter()
        plan = search.greedy_best_first_search(task, hFFHeuristic(task))
        times["search"] = time.perf_counter() - start
    except MemoryError:
        task = plan = None
        _answer({"status": "memory", "message": "the planner ran out of memory"})
        return 0
    except Exception as e:
        _answer({"status": "error", "message": f"{type(e).__name__}: {e}"})
        return 0
    if plan is None:
        _answer({"status": "unsolvable", "times": times, "operators": len(task.operators)})
        return 0
    steps = [op.name.strip("()").split() for op in plan]
    _answer({"status": "solved", "plan": steps, "times": times, "operators": len(task.operators)})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
