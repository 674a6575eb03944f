#!/usr/bin/env python3
"""Benchmark of the task planner core (plain Python, no ROS master).

For pick-and-place problems of growing size on the in-process world model (the real world model core, as in
the unit tests: a robot with an arm and a gripper, 3 extra locations, a table and a box, N products spread
over the locations, the drive/pick/place skills of the tests registered as the skill manager registers them),
with the goal "every product in the box" (a forall goal), measures:

- domain generation (reading the skills and their conditions from the world model);
- problem generation (objects, initial state, goal, the compilation of negative preconditions);
- planning: the whole pyperplan child process (greedy best-first with hFF; start-up, parse, ground, search)
  and the child's own grounding and search times;
- plan -> task (SkillHolder tree and its JSON).

Run: ``python3 skiros2_task/bench/bench_planner.py`` (``--sizes 5,10,20,40``, ``--repeat R``,
``--timeout S``).
"""

import argparse
import os
import statistics
import sys
import time

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [os.path.join(_HERE, "..", "test", "lib"),
                os.path.join(_HERE, "..", "..", "skiros2_skill", "test", "lib")]

from task_test_world import Scene  # noqa: E402

from skiros2_task.core.domain import generate_domain  # noqa: E402
from skiros2_task.core.plan_to_task import plan_to_task  # noqa: E402
from skiros2_task.core.planner import PlanningError, PyperplanPlanner  # noqa: E402
from skiros2_task.core.problem import generate_problem  # noqa: E402


def run_once(n, timeout):
    scene = Scene(n_products=n, n_locations=3)
    goal = f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x))"
    t0 = time.perf_counter()
    pdomain = generate_domain(scene.wmi)
    t1 = time.perf_counter()
    task = generate_problem(scene.wmi, pdomain, goal)
    t2 = time.perf_counter()
    planner = PyperplanPlanner(timeout=timeout)
    try:
        plan = planner.plan(task)
    except PlanningError as e:
        return {"error": e.reason}
    t3 = time.perf_counter()
    plan_to_task(plan, task, scene.skills)
    t4 = time.perf_counter()
    return {"domain": t1 - t0, "problem": t2 - t1, "plan": t3 - t2, "ground": planner.last_stats.child["ground"],
            "search": planner.last_stats.child["search"], "to_task": t4 - t3, "steps": len(plan),
            "objects": len(task.problem.objects), "facts": len(task.problem.init),
            "operators": planner.last_stats.operators}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--sizes", default="5,10,20,40", help="numbers of products (default 5,10,20,40)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per size; the median is shown (default 3)")
    parser.add_argument("--timeout", type=float, default=60.0, help="planner timeout in seconds (default 60)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    header = (f"{'products':>8} {'objects':>7} {'facts':>6} {'ops':>6} {'steps':>5} {'domain ms':>9} "
              f"{'problem ms':>10} {'plan s':>8} {'ground ms':>9} {'search s':>8} {'to task ms':>10}")
    print(header)
    print("-" * len(header))
    for n in sizes:
        runs = [run_once(n, args.timeout) for _ in range(args.repeat)]
        failed = [r["error"] for r in runs if "error" in r]
        if failed:
            print(f"{n:>8} planning failed: {', '.join(failed)}")
            continue

        def med(key, runs=runs):
            return statistics.median(r[key] for r in runs)

        r = runs[0]
        print(f"{n:>8} {r['objects']:>7} {r['facts']:>6} {r['operators']:>6} {r['steps']:>5} "
              f"{med('domain') * 1e3:>9.1f} {med('problem') * 1e3:>10.1f} {med('plan'):>8.3f} "
              f"{med('ground') * 1e3:>9.1f} {med('search'):>8.3f} {med('to_task') * 1e3:>10.1f}")


if __name__ == "__main__":
    main()
