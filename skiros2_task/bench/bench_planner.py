#!/usr/bin/env python3
"""Benchmark of the task planner core (plain Python, no ROS master).

For pick-and-place problems of growing size on the in-process world model (the real world model core, as in
the unit tests: a robot with an arm and a gripper, 3 extra locations, a table and a box, N products spread
over the locations, the drive/pick/place skills of the tests registered as the skill manager registers them),
with the goal "every product in the box" (a forall goal), measures:

- domain generation (reading the skills and their conditions from the world model);
- problem generation (objects, initial state, goal, the compilation of negative preconditions);
- planning, for each back end (pyperplan: greedy best-first with hFF; fast-downward: lama-first, when
  ``up-fast-downward`` is installed): the whole child process (start-up, parse, ground or translate, search)
  and the child's own search time;
- plan -> task (SkillHolder tree and its JSON).

Objects = products + 8 (robot, arm, gripper, table, box, 3 locations). Run:
``python3 skiros2_task/bench/bench_planner.py`` (``--sizes 5,10,20,40,70,92``, ``--planners
pyperplan,fast-downward``, ``--repeat R``, ``--timeout S``).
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
from skiros2_task.core.planner import PlanningError, fast_downward_driver, make_planner  # noqa: E402
from skiros2_task.core.problem import generate_problem  # noqa: E402


def run_once(n, timeout, planner_name):
    scene = Scene(n_products=n, n_locations=3)
    goal = f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x))"
    t0 = time.perf_counter()
    pdomain = generate_domain(scene.wmi)
    t1 = time.perf_counter()
    task = generate_problem(scene.wmi, pdomain, goal)
    t2 = time.perf_counter()
    planner = make_planner(planner_name, timeout=timeout)
    try:
        plan = planner.plan(task)
    except PlanningError as e:
        return {"error": e.reason}
    t3 = time.perf_counter()
    plan_to_task(plan, task, scene.skills)
    t4 = time.perf_counter()
    return {"domain": t1 - t0, "problem": t2 - t1, "plan": t3 - t2, "search": planner.last_stats.child.get("search", 0.0),
            "to_task": t4 - t3, "steps": len(plan), "objects": len(task.problem.objects),
            "facts": len(task.problem.init), "operators": planner.last_stats.operators}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--sizes", default="5,10,20,40,70,92", help="numbers of products (default 5,10,20,40,70,92)")
    parser.add_argument("--planners", default="pyperplan,fast-downward",
                        help="back ends (default pyperplan,fast-downward; fast-downward only when installed)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per size; the median is shown (default 3)")
    parser.add_argument("--timeout", type=float, default=120.0, help="planner timeout in seconds (default 120)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    if "fast-downward" in planners and fast_downward_driver() is None:
        print("fast-downward: not installed (pip install -r skiros2/skiros2/requirements-planners.txt), skipped")
        planners.remove("fast-downward")
    header = (f"{'planner':>13} {'products':>8} {'objects':>7} {'facts':>6} {'ops':>6} {'steps':>5} "
              f"{'domain ms':>9} {'problem ms':>10} {'plan s':>8} {'search s':>8} {'to task ms':>10}")
    print(header)
    print("-" * len(header))
    for n in sizes:
        for name in planners:
            runs = [run_once(n, args.timeout, name) for _ in range(args.repeat)]
            failed = [r["error"] for r in runs if "error" in r]
            if failed:
                print(f"{name:>13} {n:>8} planning failed: {', '.join(failed)}", flush=True)
                continue

            def med(key, runs=runs):
                return statistics.median(r[key] for r in runs)

            r = runs[0]
            print(f"{name:>13} {n:>8} {r['objects']:>7} {r['facts']:>6} {r['operators']:>6} {r['steps']:>5} "
                  f"{med('domain') * 1e3:>9.1f} {med('problem') * 1e3:>10.1f} {med('plan'):>8.3f} "
                  f"{med('search'):>8.3f} {med('to_task') * 1e3:>10.1f}", flush=True)


if __name__ == "__main__":
    main()
