#!/usr/bin/env python3
"""Benchmark of the skill engine (plain Python, no ROS master).

Measures, on the in-process world model (the real world model core, as in the unit tests):

1. engine cost per node per tick for trees of 10, 100 and 1000 running primitives under a ParallelFf, next to raw
   py_trees for the same shape (a Parallel of behaviours that return RUNNING);
2. the highest tick rate a 100-node tree sustains (ticks back to back), and the CPU it needs at 100 Hz;
3. 10 and 20 concurrent tasks of 32 nodes each (every node ticked every tick) at 25 Hz: the rate held and the
   CPU used (``time.process_time`` over a fixed wall time), with and without a progress snapshot per task tick;
   next to it the CPU the same work needs when the loops run back to back (warm caches: what the rate-based
   figure tends to on a quiet machine);
4. the engine's part of the start latency: building a task of one primitive and ticking it to its first execute.

Run: ``python3 skiros2_skill/bench/bench_engine.py`` (``--quick`` for a short run, ``--duration S`` per rate test).
"""

import argparse
import gc
import os
import sys
import time

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(_HERE, "..", "test", "lib"))

import py_trees  # noqa: E402
from local_wmi import LocalWorldModelInterface  # noqa: E402

from skiros2_common.core.abstract_skill import State  # noqa: E402
from skiros2_skill.core.instanciator import SkillInstanciator  # noqa: E402
from skiros2_skill.core.skill import ParallelFf, Root, Skill, SkillWrapper  # noqa: E402
from skiros2_skill.core.task import Task  # noqa: E402


class _Running(py_trees.behaviour.Behaviour):
    def update(self):
        return py_trees.common.Status.RUNNING


def setup():
    wmi = LocalWorldModelInterface("bench_scene", make_cache=True)  # as the skill manager node has it
    robot = wmi.add("cora:Robot", "bench_robot", {"skiros:SkillMgr": "bench_robot", "skiros:PositionX": 0.0,
                                                  "skiros:PositionY": 0.0, "skiros:PositionZ": 0.0,
                                                  "skiros:OrientationW": 1.0})
    inst = SkillInstanciator(wmi)
    inst.load_library("skiros2_skill_test_lib")
    inst.add_instance("scripted")
    return wmi, inst, robot


def primitive(inst, i):
    w = SkillWrapper("skiros:Scripted", "scripted", inst)
    w.specifyParamDefault("Name", f"p{i}")
    w.specifyParamDefault("Ticks", 10**9)
    w.specifyParamDefault("Outcome", "running")
    return w


def flat_task(wmi, inst, n):
    root = Root("root", wmi)
    root(Skill("|ff|", ParallelFf(), wmi)(*[primitive(inst, i) for i in range(n)]))
    return Task(root, wmi, inst)


def nested_task(wmi, inst):
    """32 nodes: root, a parallel, 3 parallels of 9 running primitives each."""
    root = Root("root", wmi)
    groups = [Skill("|ff|", ParallelFf(), wmi)(*[primitive(inst, 9 * g + i) for i in range(9)]) for g in range(3)]
    root(Skill("|ff|", ParallelFf(), wmi)(*groups))
    return Task(root, wmi, inst)


def raw_tree(n):
    parallel = py_trees.composites.Parallel("p", py_trees.common.ParallelPolicy.SuccessOnAll(),
                                            [_Running(str(i)) for i in range(n)])
    return py_trees.composites.Sequence("root", True, [py_trees.composites.Sequence("n", True, [parallel])])


def time_ticks(tick, count):
    gc.collect()
    start = time.perf_counter()
    for _ in range(count):
        tick()
    return (time.perf_counter() - start) / count


def bench_per_node(wmi, inst, sizes, budget_s):
    rows = []
    for n in sizes:
        task = flat_task(wmi, inst, n)
        assert task.tick() is State.Running, task.message
        count = max(5, int(budget_s / (n * 20e-6)))
        engine = min(time_ticks(task.tick, count) for _ in range(3))
        raw = raw_tree(n)
        raw.tick_once()
        base = min(time_ticks(raw.tick_once, count) for _ in range(3))
        nodes = len(task.nodes())
        rows.append((n, nodes, engine, base))
        task.preempt()
        task.tick()
    return rows


def run_at_rate(tasks, rate, duration, snapshot=False):
    """Ticks every task at ``rate`` Hz for ``duration`` s of wall time; returns (achieved Hz, CPU fraction)."""
    period = 1.0 / rate
    gc.collect()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    next_tick = wall0
    loops = 0
    while True:
        now = time.perf_counter()
        if now - wall0 >= duration:
            break
        if now < next_tick:
            time.sleep(next_tick - now)
            continue
        for t in tasks:
            t.tick()
            if snapshot:
                t.snapshot()
        loops += 1
        next_tick += period
        if next_tick < time.perf_counter() - period:  # fell behind: do not try to catch up
            next_tick = time.perf_counter()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    return loops / wall, cpu / wall


def bench_max_rate(wmi, inst, duration):
    task = flat_task(wmi, inst, 98)  # 98 primitives + parallel + root = 100 nodes
    task.tick()
    nodes = len(task.nodes())
    per_tick = min(time_ticks(task.tick, 200) for _ in range(3))
    rate, cpu = run_at_rate([task], 100.0, duration)
    task.preempt()
    task.tick()
    return nodes, 1.0 / per_tick, rate, cpu


def bench_concurrent(wmi, inst, counts, duration):
    rows = []
    for count in counts:
        for snapshot in (False, True):
            tasks = [nested_task(wmi, inst) for _ in range(count)]
            for t in tasks:
                assert t.tick() is State.Running, t.message
            def one_loop(tasks=tasks, snapshot=snapshot):
                for t in tasks:
                    t.tick()
                    if snapshot:
                        t.snapshot()

            gc.collect()
            cpu0 = time.process_time()
            for _ in range(50):
                one_loop()
            warm = (time.process_time() - cpu0) / 50 * 25.0  # CPU fraction at 25 Hz, ticks back to back
            rate, cpu = run_at_rate(tasks, 25.0, duration, snapshot)
            rows.append((count, len(tasks[0].nodes()), snapshot, rate, cpu, warm))
            for t in tasks:
                t.preempt()
                t.tick()
    return rows


def bench_start_latency(wmi, inst, repeats=200):
    samples = []
    for i in range(repeats):
        start = time.perf_counter()
        root = Root("root", wmi)
        w = SkillWrapper("skiros:Scripted", "scripted", inst)
        w.specifyParamDefault("Name", f"l{i}")
        root.addChild(w)
        task = Task(root, wmi, inst)
        task.tick()
        samples.append(time.perf_counter() - start)
    samples.sort()
    return samples[len(samples) // 2], samples[int(len(samples) * 0.95)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="short runs (a smoke test of the benchmark)")
    parser.add_argument("--duration", type=float, default=5.0, help="seconds per fixed-rate measurement")
    args = parser.parse_args(argv)
    duration = 1.0 if args.quick else args.duration
    budget = 0.05 if args.quick else 0.5
    import skiros2_common.tools.logger as log

    log.set_level("warn")
    from skiros2_skill_test_lib import journal

    journal.record = lambda event, name: None  # the test skills journal every call; not wanted here
    wmi, inst, _ = setup()
    print(f"python {sys.version.split()[0]}, py_trees {py_trees.version.__version__}")

    print("\n1. cost per node per tick (flat ParallelFf of running primitives)")
    print(f"{'primitives':>10} {'nodes':>6} {'engine us/node':>15} {'py_trees us/node':>17} {'engine-only':>12}")
    for n, nodes, engine, base in bench_per_node(wmi, inst, (10, 100, 1000), budget):
        print(f"{n:>10} {nodes:>6} {engine / nodes * 1e6:>15.1f} {base / (n + 3) * 1e6:>17.1f} "
              f"{(engine - base) / nodes * 1e6:>12.1f}")

    nodes, max_rate, rate, cpu = bench_max_rate(wmi, inst, duration)
    print(f"\n2. {nodes}-node tree: highest tick rate {max_rate:.0f} Hz (back to back); "
          f"at 100 Hz: {rate:.1f} Hz held, {cpu * 100:.1f}% of a core")

    print("\n3. concurrent tasks at 25 Hz")
    print(f"{'tasks':>6} {'nodes/task':>11} {'snapshot':>9} {'rate Hz':>8} {'CPU % of a core':>16} "
          f"{'(ticks back to back)':>21}")
    for count, per_task, snapshot, rate, cpu, warm in bench_concurrent(wmi, inst, (10, 20), duration):
        print(f"{count:>6} {per_task:>11} {'yes' if snapshot else 'no':>9} {rate:>8.1f} {cpu * 100:>16.1f} "
              f"{warm * 100:>20.1f}%")

    median, p95 = bench_start_latency(wmi, inst, 50 if args.quick else 200)
    print(f"\n4. engine start latency (build a 1-primitive task, tick to its first execute, grounding Robot): "
          f"median {median * 1e3:.2f} ms, p95 {p95 * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
