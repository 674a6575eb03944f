#!/usr/bin/env python3
"""Benchmark of the GUI's responsiveness: the Qt event loop's longest stall and the GUI's CPU share.

    python3 skiros2_gui/bench/bench_gui.py [--quick] [--duration S] [--tasks N] [--rate HZ]

It starts its own roscore, a world model server and a skill manager (the GUI tests' skill library), and runs the
combined GUI (all tabs, Qt's offscreen platform) in this process, showing the Task tab with every task's tree
expanded and the selected task's graph. A 5 ms Qt timer measures the event loop: its stall is the longest gap
between two of its timeouts minus the period. Scenarios:

1. idle: the GUI connected, no task;
2. N tasks (default 20) of ``gui_bench_tree`` (31 nodes, every node running, every node ticked at every tick) at
   the manager's rate (default 25 Hz): N progress messages per tick;
3. the world model down (SIGKILL) and 4. the world model stopped (SIGSTOP: connections open, no answer), each
   while the GUI is asked to reload the scene, select elements and edit a property every 0.2 s, and the tasks run.

CPU is this process's user + system time (the GUI and its rospy threads) over wall time, in % of one core.
Targets: longest stall under 50 ms in every scenario, CPU under 25 % of a core with the tasks. The last line says
whether they were met; the exit code is 1 when not. Next to each stall, "ref stall" is the longest stall of a bare
Qt event loop in its own process at the same time: what the machine's load alone costs.

Debug aids: ``BENCH_GUI_TRACE=1`` prints, per scenario, the worst gap with the GUI thread's own CPU time in it, the
garbage collector's pauses by generation and where the threads were while the loop was late;
``BENCH_GUI_PROFILE=1`` profiles the GUI thread during the 20-task scenario.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
LIB = os.path.join(os.path.dirname(HERE), "test", "lib")
STALL_TARGET_MS = 50.0
CPU_TARGET = 25.0


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--duration", type=float, default=20.0, help="seconds per scenario (default 20)")
    p.add_argument("--tasks", type=int, default=20, help="tasks running at once (default 20)")
    p.add_argument("--rate", type=float, default=25.0, help="the skill manager's tick rate (default 25 Hz)")
    p.add_argument("--quick", action="store_true", help="5 s per scenario (a smoke run)")
    return p.parse_args(argv)


class Probe:
    """A 5 ms QTimer; ``gaps`` are the times between its timeouts."""

    def __init__(self, period_ms=5):
        from python_qt_binding.QtCore import QTimer

        self.period = period_ms / 1000.0
        self.gaps = []
        self._last = None
        self.timer = QTimer()
        self.timer.setInterval(period_ms)
        self.timer.timeout.connect(self._tick)

    def _tick(self):
        now, cpu = time.perf_counter(), time.thread_time()
        if self._last is not None:
            gap = now - self._last
            self.gaps.append(gap)
            if gap > self.worst[0]:
                self.worst = (gap, cpu - self._last_cpu)
        self._last, self._last_cpu = now, cpu

    def start(self):
        self.gaps = []
        self._last = None
        self.worst = (0.0, 0.0)       # the longest gap and the GUI thread's CPU time within it
        self.timer.start()

    def stop(self):
        self.timer.stop()

    def stall_ms(self):
        return max(0.0, (max(self.gaps) - self.period) * 1000.0) if self.gaps else float("nan")

    def p99_ms(self):
        if len(self.gaps) < 100:
            return float("nan")
        return max(0.0, (statistics.quantiles(self.gaps, n=100)[98] - self.period) * 1000.0)


GC_PAUSES = {0: [], 1: [], 2: []}
_gc_started = {}


def _gc_callback(phase, info):
    if phase == "start":
        _gc_started["t"] = time.perf_counter()
    elif "t" in _gc_started:
        GC_PAUSES[info["generation"]].append(time.perf_counter() - _gc_started.pop("t"))


def threading_ident():
    import threading

    return threading.get_ident()


class StallTracer:
    """Debug aid (BENCH_GUI_TRACE=1): a thread that prints the GUI thread's stack while the probe is late."""

    def __init__(self, probe, late_s=0.03):
        import collections
        import threading
        import traceback

        self.probe, self.late = probe, late_s
        self.main = threading.main_thread().ident
        self.seen = collections.Counter()
        self._tb = traceback
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self._stop.wait(0.01):
            last = self.probe._last
            if last is not None and time.perf_counter() - last > self.late:
                for ident, frame in sys._current_frames().items():
                    if ident == threading_ident():
                        continue
                    stack = self._tb.extract_stack(frame)[-4:]
                    where = " <- ".join(f"{os.path.basename(f.filename)}:{f.lineno}:{f.name}" for f in reversed(stack))
                    if "wait" in where or "select" in where or "sleep" in where:
                        continue
                    self.seen[("MAIN " if ident == self.main else "") + where] += 1

    def report(self):
        self._stop.set()
        for where, n in self.seen.most_common(12):
            print(f"{n:5d} x {where}")


REFERENCE_PROBE = """
import os, sys, time
from python_qt_binding.QtCore import QEventLoop, QTimer
from python_qt_binding.QtWidgets import QApplication
app = QApplication(["reference"])
gaps, last = [], [None]
def tick():
    now = time.perf_counter()
    if last[0] is not None:
        gaps.append(now - last[0])
    last[0] = now
timer = QTimer(); timer.setInterval(5); timer.timeout.connect(tick); timer.start()
loop = QEventLoop(); QTimer.singleShot(int(float(sys.argv[1]) * 1000), loop.quit); loop.exec_()
print(max(0.0, (max(gaps) - 0.005) * 1000.0) if gaps else float("nan"))
"""


def start_reference(duration):
    """A bare Qt event loop in its own process, timed like the GUI's: what the machine's load alone costs."""
    import subprocess

    return subprocess.Popen([sys.executable, "-c", REFERENCE_PROBE, str(duration)], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)


def reference_stall(proc):
    try:
        out, _ = proc.communicate(timeout=30)
        return float(out.strip().splitlines()[-1])
    except (ValueError, IndexError, OSError):
        return float("nan")


def cpu_seconds():
    t = os.times()
    return t.user + t.system


def run_scenario(app, probe, duration, action=None, every=0.2):
    """Runs the Qt event loop for ``duration`` s (``action`` every ``every`` s); returns (stall, p99, cpu %)."""
    from python_qt_binding.QtCore import QEventLoop, QTimer

    loop = QEventLoop()
    stop = QTimer()
    stop.setSingleShot(True)
    stop.timeout.connect(loop.quit)
    actor = QTimer()
    if action is not None:
        actor.timeout.connect(action)
        actor.start(int(every * 1000))
    reference = start_reference(duration)
    probe.start()
    cpu0, wall0 = cpu_seconds(), time.perf_counter()
    stop.start(int(duration * 1000))
    loop.exec_()
    cpu = (cpu_seconds() - cpu0) / (time.perf_counter() - wall0) * 100.0
    probe.stop()
    actor.stop()
    ref = reference_stall(reference)
    if os.environ.get("BENCH_GUI_TRACE"):
        print("gc pauses (ms, by generation):", {g: round(max(v) * 1000, 1) for g, v in GC_PAUSES.items() if v},
              {g: len(v) for g, v in GC_PAUSES.items()})
        for v in GC_PAUSES.values():
            v.clear()
        gap, busy = probe.worst
        print(f"worst gap {gap * 1000:.1f} ms, GUI thread busy {busy * 1000:.1f} ms of it; load {os.getloadavg()[0]:.1f}")
    return probe.stall_ms(), probe.p99_ms(), cpu, ref, os.getloadavg()[0]


def main(argv=None):
    args = parse_args(argv)
    duration = 5.0 if args.quick else args.duration
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.gettempdir())

    import rospy
    from python_qt_binding.QtWidgets import QApplication

    from skiros2_common.core.world_element import Element
    from skiros2_common.testing import NodeProcess, RosMaster, wait_for

    home = tempfile.mkdtemp(prefix="skiros2_bench_gui_")
    master = RosMaster(os.path.join(home, "ros_home")).start()
    os.environ.update({k: v for k, v in master.env.items() if k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    env = dict(master.env, PYTHONPATH=LIB + os.pathsep + os.environ.get("PYTHONPATH", ""))
    workspace = os.path.join(home, "workspace")
    os.makedirs(workspace)
    wm_cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", "_journal:=false",
              f"_workspace_dir:={workspace}", "_reasoners_pkgs:=[skiros2_std_reasoners]"]
    wm = NodeProcess(wm_cmd, env, os.path.join(home, "wm.log")).start()
    manager = None
    results = []
    widget = None
    try:
        rospy.init_node("bench_gui", anonymous=True, disable_signals=True)
        wm.wait_for_services(["/wm/get", "/wm/modify"], 60)
        manager = NodeProcess(["rosrun", "skiros2_skill", "skill_manager_node", "__name:=test_robot",
                               "_prefix:=skiros", "_verbose:=false", f"_tick_rate:={args.rate}",
                               "_libraries_list:=[skiros2_gui_test_lib]", "_skill_list:=[gui_step, gui_bench_tree]"],
                              env, os.path.join(home, "manager.log")).start()
        manager.wait_for_services(["/test_robot/get_skills", "/test_robot/command"], 60)

        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        wmi = WorldModelInterface("bench_gui")
        for i in range(30):
            e = Element("skiros:Product", f"bench_object_{i}")
            e.setProperty("skiros:Weight", 0.1 * i)
            e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
            wmi.add_element(e)

        app = QApplication.instance() or QApplication(["bench_gui"])
        from skiros2_gui.widgets.main_widget import SkirosWidget

        widget = SkirosWidget()
        widget.resize(1280, 800)
        widget.show()
        skills, world = widget.skills, widget.world_model
        import gc

        gc.freeze()            # as the standalone host does once its window is open

        def settle(predicate, timeout):
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                app.processEvents()
                if predicate():
                    return True
                time.sleep(0.005)
            return False

        if not settle(lambda: "/test_robot" in skills.agents and len(world.tree.ids()) > 30, 60):
            raise RuntimeError("the GUI did not connect to the world model and the skill manager")
        probe = Probe()
        tracer = StallTracer(probe) if os.environ.get("BENCH_GUI_TRACE") else None
        if tracer is not None:
            import gc

            gc.callbacks.append(_gc_callback)
        results.append(("idle (connected, no task)",) + run_scenario(app, probe, duration))

        robot = skills.backend.layer.get_agent("/test_robot")
        holder = robot.get_skill("gui_bench_tree")
        ids = [robot.execute(skill_list=[holder]) for _ in range(args.tasks)]
        if min(ids) < 0:
            raise RuntimeError(f"the manager refused a task: {ids}")
        keys = [("/test_robot", tid) for tid in ids]
        if not settle(lambda: all(skills.task_tree.task(k) is not None for k in keys), 30):
            raise RuntimeError("not every task appeared in the GUI")
        skills.task_tree.expandAll()
        skills.task_tree.select_task(keys[0])
        skills.task_tabs.setCurrentIndex(0)
        m0 = skills.backend.merger.messages
        t0 = time.perf_counter()
        profile = None
        if os.environ.get("BENCH_GUI_PROFILE"):
            import cProfile

            profile = cProfile.Profile()
            profile.enable()
        stall, p99, cpu, ref, load = run_scenario(app, probe, duration)
        if profile is not None:
            import pstats

            profile.disable()
            pstats.Stats(profile).sort_stats("tottime").print_stats(25)
        rate = (skills.backend.merger.messages - m0) / (time.perf_counter() - t0)
        results.append((f"{args.tasks} tasks x 31 nodes at {args.rate:g} Hz ({rate:.0f} msg/s), Task tab", stall, p99,
                        cpu, ref, load))
        skills.task_tabs.setCurrentIndex(1)
        results.append((f"{args.tasks} tasks, graph of one task shown",) + run_scenario(app, probe, duration))
        skills.task_tabs.setCurrentIndex(0)

        elements = [i for i in world.tree.ids() if "Product" in i]
        counter = {"n": 0}

        def poke():
            """What a user does: reload, select, edit (each one world-model call off the GUI thread)."""
            n = counter["n"] = counter["n"] + 1
            world.backend.request_scene()
            world.tree.select(elements[n % len(elements)])
            row = world.properties.key_row("skiros:Weight")
            if row >= 0:
                world.properties.item(row, 1).setText(repr(0.5 + n * 1e-3))

        widget.tabs.setCurrentWidget(world)
        world.backend.wm_timeout = 2.0
        os.killpg(wm.pid, signal.SIGSTOP)
        try:
            results.append(("world model stopped (SIGSTOP), user acting every 0.2 s",)
                           + run_scenario(app, probe, duration, poke))
        finally:
            os.killpg(wm.pid, signal.SIGCONT)
        settle(lambda: world.backend.scene.in_sync, 30)
        os.killpg(wm.pid, signal.SIGKILL)
        wm.proc.wait(10)
        wait_for(lambda: not wm.alive(), 5)
        results.append(("world model down (SIGKILL), user acting every 0.2 s",)
                       + run_scenario(app, probe, duration, poke))
        late = skills.backend.runner.late_answers
        if tracer is not None:
            tracer.report()
    finally:
        if widget is not None:
            widget.shutdown()
        for node in (manager, wm):
            if node is not None:
                node.stop()
        rospy.signal_shutdown("bench done")
        master.stop()

    print()
    print(f"{'scenario':62s} {'stall ms':>9s} {'p99 ms':>8s} {'CPU %':>7s} {'ref stall':>10s} {'load':>5s}")
    for name, stall, p99, cpu, ref, load in results:
        print(f"{name:62s} {stall:9.1f} {p99:8.1f} {cpu:7.1f} {ref:10.1f} {load:5.1f}")
    print(f"(ref stall: a bare Qt event loop in its own process at the same time, the machine's share of a stall; "
          f"load: 1-min load average of the {os.cpu_count()} CPUs; late answers dropped after a timeout: {late}; "
          f"{duration:g} s per scenario)")
    misses = [f"{name}: stall {stall:.1f} ms" for name, stall, *_ in results if not stall < STALL_TARGET_MS]
    misses += [f"{name}: CPU {cpu:.1f} %" for name, _s, _p, cpu, *_ in results[1:3] if not cpu < CPU_TARGET]
    if misses:
        print("TARGET MISSED: " + "; ".join(misses))
        return 1
    print(f"targets met: every stall under {STALL_TARGET_MS:g} ms, CPU with the tasks under {CPU_TARGET:g} % of a core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
