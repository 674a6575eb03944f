#!/usr/bin/env python3
"""Instructions per node per tick, counted by valgrind's callgrind: a figure that, unlike the timings, does not
depend on what else the machine runs (this one is shared), so two versions of the engine compare to a fraction of
a percent.

Two loops, each over 20 tasks, counted between 5 and 25 rounds (the difference, so that start-up, imports and
the first ticks do not count), with ``PYTHONHASHSEED=0``:

- ``engine``: ``Task.tick`` of 20 tasks of 32 running ``scripted`` primitives (the engine benchmark's nested tree);
- ``manager``: the skill manager's tick loop (``TaskTable.tick_loop``, its bookkeeping included) over 20
  ``bench_tree`` tasks of 30 nodes, on the in-process world model, without ROS.

Run: ``python3 skiros2_skill/bench/bench_instructions.py`` (needs ``valgrind``: ``apt-get install valgrind``;
about two minutes). ``--loop engine`` or ``--loop manager`` for one of them. To compare with another version, run
the same script with that version's sources first on PYTHONPATH.
"""

import argparse
import inspect
import os
import re
import shutil
import subprocess
import sys
import tempfile

_HERE = os.path.dirname(os.path.abspath(__file__))
_PKG = os.path.dirname(_HERE)
ROUNDS = (5, 25)
TASKS = 20


def _engine_tasks():
    sys.path.insert(0, _HERE)
    import bench_engine as b
    from skiros2_skill_test_lib import journal

    journal.record = lambda event, name: None
    wmi, inst, _ = b.setup()
    tasks = [b.nested_task(wmi, inst) for _ in range(TASKS)]
    nodes = len(tasks[0].nodes())

    def loop():
        for t in tasks:
            t.tick()

    return loop, nodes


def _manager_loop():
    sys.path[:0] = [os.path.join(_PKG, "test", "integration", "lib"), os.path.join(_PKG, "test", "lib")]
    from local_wmi import LocalWorldModelInterface

    try:
        from skiros2_skill.core.skill_manager import SkillManager
    except ImportError:  # older versions had it in ros/ only
        from skiros2_skill.ros.skill_manager import SkillManager

    wmi = LocalWorldModelInterface()
    wmi.robot = wmi.add("cora:Robot", "skiros:bench_robot", {"skiros:SkillMgr": "/bench_robot"})
    wmi.set_default_prefix = lambda prefix: None
    wmi.get_super_class = lambda cls: None
    wmi.add_class = lambda cls, parent: True
    real_add = wmi.add_element

    def add_element(e, context_id="scene"):  # the local ontology has no classes for the bench skills
        if e.type.startswith("skiros:") and e.label and e.getRelations(pred="skiros:hasSkill"):
            e._id = "skiros:Skill-900"
            return e
        return real_add(e, context_id)

    wmi.add_element = add_element
    sm = SkillManager("skiros", "skiros:bench_robot", False, wmi=wmi, node_name="/bench_robot")
    sm.load_skills("skiros2_skill_ros_test_lib")
    sm.add_skill("bench_tree")
    for _ in range(TASKS):
        sm.add_task([sm.skills["bench_tree"].copy()], start=False)  # paused: the ticker leaves them alone
    ticker = getattr(sm, "ticker", None) or sm._ticker  # older versions had no public accessor
    ticker.stop()  # from here the loop is ticked by hand
    for task in sm.tasks.values():
        task.resume()
    owner = getattr(sm, "task_table", sm)  # the ticker's owner (older versions: the manager itself)
    tick_loop = getattr(owner, "tick_loop", None) or owner._tick_loop
    # the thread argument the loop takes (older versions of the manager took none: they compare as well)
    args = (ticker.current,) if len(inspect.signature(tick_loop).parameters) else ()

    def loop():
        tick_loop(*args)

    loop()
    return loop, len(next(iter(sm.tasks.values())).nodes())


def child(kind, rounds):
    """Runs ``rounds`` rounds of the loop with callgrind's instrumentation on (under valgrind)."""
    import skiros2_common.tools.logger as log

    log.set_level("warn")
    loop, nodes = _engine_tasks() if kind == "engine" else _manager_loop()
    for _ in range(3):
        loop()
    pid = str(os.getpid())
    subprocess.run(["callgrind_control", "-i", "on", pid], capture_output=True, check=False)
    for _ in range(rounds):
        loop()
    subprocess.run(["callgrind_control", "-i", "off", pid], capture_output=True, check=False)
    print(f"nodes per task: {nodes}")


def count(kind, rounds, workdir):
    out = os.path.join(workdir, f"{kind}_{rounds}.out")
    env = dict(os.environ, PYTHONHASHSEED="0")
    res = subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no", f"--callgrind-out-file={out}",
                          sys.executable, os.path.abspath(__file__), "--child", kind, str(rounds)],
                         capture_output=True, text=True, env=env, check=False)
    collected = re.search(r"Collected : (\d+)", res.stderr)
    nodes = re.search(r"nodes per task: (\d+)", res.stdout)
    if res.returncode != 0 or not collected or not nodes:
        raise SystemExit(f"the {kind} run under valgrind failed:\n{res.stdout[-2000:]}{res.stderr[-2000:]}")
    return int(collected.group(1)), int(nodes.group(1))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--loop", choices=("engine", "manager", "both"), default="both")
    parser.add_argument("--child", nargs=2, metavar=("LOOP", "ROUNDS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child[0], int(args.child[1]))
        return 0
    if shutil.which("valgrind") is None or shutil.which("callgrind_control") is None:
        print("bench_instructions: valgrind is not installed (apt-get install valgrind)", file=sys.stderr)
        return 2
    kinds = ("engine", "manager") if args.loop == "both" else (args.loop,)
    with tempfile.TemporaryDirectory(prefix="skiros2_bench_") as workdir:
        for kind in kinds:
            (low, nodes), (high, _) = (count(kind, r, workdir) for r in ROUNDS)
            node_ticks = (ROUNDS[1] - ROUNDS[0]) * TASKS * nodes
            print(f"{kind}: {(high - low) / node_ticks:,.0f} instructions per node per tick "
                  f"({TASKS} tasks of {nodes} nodes, {ROUNDS[1] - ROUNDS[0]} rounds)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
