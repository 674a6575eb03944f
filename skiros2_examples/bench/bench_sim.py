#!/usr/bin/env python3
"""Benchmark of the simulator use cases with the whole stack running, as the headless demo runs them.

Each run starts a fresh roscore (free port), ``roslaunch skiros2_examples pick_place_sim.launch runner:=false``
(simulator at real time, robot_state_publisher, world model, skill manager, task manager, stop guard) and the demo
runner, as ``demo.sh`` does, and measures:

- wall time from the launch to the runner's RESULT line (start-up included), and whether it said success;
- the simulation's real-time factor while the task runs (``/sim/measured_real_time_factor``, every 2 s);
- CPU of each node while the task runs (user + system time from ``/proc/<pid>/stat``, % of one core), from the
  runner's "ready" line to its RESULT line.

Usage::

    source ~/.cache/skiros2/ws-*/env.sh
    python3 skiros2_examples/bench/bench_sim.py                 # 5 runs of use case A
    python3 skiros2_examples/bench/bench_sim.py --runs 1 --launch two_robots_sim.launch

Targets (2-core machine): the headless demo under 90 s, the simulation at 1x real time or better, 5 of 5 runs
succeed.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client

RUNNERS = {"pick_place_sim.launch": ["_goal:=(skiros:contain tray_b cube_red)"],
           "two_robots_sim.launch": ["_robots:=[mobile_panda, mobile_panda_2]", "_planner:=sequence",
                                     '_goals:=["(skiros:contain tray_b cube_red)", "(skiros:contain tray_d cube_blue)"]']}
NODES = ("/sim", "/wm", "/tm", "/mobile_panda", "/mobile_panda_2", "/mobile_panda/robot_state_publisher",
         "/mobile_panda_2/robot_state_publisher", "/stop_guard", "/map2world")


def cpu_seconds(pid):
    """User + system CPU seconds of a process (all its threads)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def node_pids(uri):
    """{node name: pid} of the nodes in NODES that run on the master ``uri``."""
    import rosgraph

    master = rosgraph.Master("/bench_sim", master_uri=uri)
    pids = {}
    for name in NODES:
        try:
            code, _, pid = xmlrpc.client.ServerProxy(master.lookupNode(name)).getPid("/bench_sim")
        except (rosgraph.MasterError, OSError):
            continue
        if code == 1:
            pids[name] = pid
    return pids


class Lines:
    """Reads a process's output in a thread; remembers when lines with given marks appeared."""

    def __init__(self, proc, marks, echo=False):
        self.proc, self.marks, self.echo = proc, marks, echo
        self.seen = {}
        self.lines = []
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            if self.echo:
                print("    " + line.rstrip("\n"), flush=True)
            for mark in self.marks:
                if mark in line and mark not in self.seen:
                    self.seen[mark] = time.monotonic()


def one_run(index, args, tmp):
    from skiros2_common.testing import NodeProcess, RosMaster

    master = RosMaster(os.path.join(tmp, f"ros_home_{index}")).start()
    env = dict(master.env)
    t0 = time.monotonic()
    launch = NodeProcess(["roslaunch", "--wait", "skiros2_examples", args.launch, "runner:=false", *args.launch_args],
                         env, os.path.join(tmp, f"launch_{index}.log")).start()
    rtf = subprocess.Popen(["rostopic", "echo", "-p", "/sim/measured_real_time_factor"], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    rtf_lines = Lines(rtf, [])
    runner = subprocess.Popen(["rosrun", "skiros2_examples", "pick_place_runner", *RUNNERS[args.launch]], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = Lines(runner, ["ready", "RESULT:"], echo=args.verbose)
    cpu_start, pids = {}, {}
    try:
        while runner.poll() is None:
            if "ready" in out.seen and not pids:
                pids = node_pids(master.uri)
                cpu_start = {n: (cpu_seconds(p), time.monotonic()) for n, p in pids.items()}
                ready_at = time.monotonic()
            time.sleep(0.05)
        out.thread.join(5)
        end = time.monotonic()
        cpu = {}
        for name, pid in pids.items():
            try:
                used = cpu_seconds(pid) - cpu_start[name][0]
            except OSError:
                continue
            cpu[name] = 100.0 * used / (end - cpu_start[name][1])
        result = next((line for line in out.lines if line.startswith("RESULT:")), "RESULT: none")
        factors = []
        for line in rtf_lines.lines[1:]:
            try:
                stamp, value = line.split(",")
                factors.append(float(value))
            except ValueError:
                continue
        task = end - ready_at if pids else float("nan")
        return {"wall": out.seen.get("RESULT:", end) - t0, "task": task, "ok": result.startswith("RESULT: success"),
                "result": result, "rtf": factors[1:] or factors, "cpu": cpu}
    finally:
        for proc in (runner, rtf):
            if proc.poll() is None:
                proc.terminate()
                proc.wait(10)
        launch.stop()
        master.stop()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--launch", choices=sorted(RUNNERS), default="pick_place_sim.launch")
    parser.add_argument("--verbose", action="store_true", help="show the runner's output")
    parser.add_argument("launch_args", nargs="*", help="more launch arguments, e.g. real_time_factor:=2")
    args = parser.parse_args()
    tmp = tempfile.mkdtemp(prefix="skiros2_bench_sim_")
    print(f"{args.runs} runs of {args.launch} {' '.join(args.launch_args)} (load average "
          f"{os.getloadavg()[0]:.2f}, {os.cpu_count()} cores; logs in {tmp})", flush=True)
    runs = []
    for i in range(args.runs):
        run = one_run(i, args, tmp)
        runs.append(run)
        factors = run["rtf"]
        rtf = f"{min(factors):.2f}-{max(factors):.2f} (mean {statistics.mean(factors):.2f})" if factors else "n/a"
        print(f"run {i + 1}: {'success' if run['ok'] else 'FAILURE'}, {run['wall']:.1f} s from launch to result "
              f"(task {run['task']:.1f} s), real-time factor {rtf}", flush=True)
        if not run["ok"]:
            print(f"    {run['result']}", flush=True)
    ok = sum(r["ok"] for r in runs)
    walls = [r["wall"] for r in runs]
    factors = [f for r in runs for f in r["rtf"]]
    print(f"\nsucceeded {ok} of {len(runs)}; launch to result: median {statistics.median(walls):.1f} s, "
          f"max {max(walls):.1f} s")
    if factors:
        print(f"real-time factor while the task runs: min {min(factors):.2f}, mean {statistics.mean(factors):.2f}")
    print("CPU while the task runs (% of one core, mean over the runs):")
    names = sorted({n for r in runs for n in r["cpu"]}, key=lambda n: -statistics.mean(
        [r["cpu"].get(n, 0.0) for r in runs]))
    for name in names:
        values = [r["cpu"][name] for r in runs if name in r["cpu"]]
        print(f"  {name:40s} {statistics.mean(values):5.1f} %  (min {min(values):.1f}, max {max(values):.1f})")
    print(f"  {'all':40s} {sum(statistics.mean([r['cpu'].get(n, 0.0) for r in runs]) for n in names):5.1f} %")
    return 0 if ok == len(runs) else 1


if __name__ == "__main__":
    sys.exit(main())
