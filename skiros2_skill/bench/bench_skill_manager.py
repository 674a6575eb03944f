#!/usr/bin/env python3
"""Benchmark of the skill manager node over ROS.

Starts its own roscore (free port), a world model server and a skill manager ``/bench_robot`` (the integration
tests' skill library, ``test/integration/lib``), then measures:

1. start latency: from the ``~command`` start call to the first ``execute`` of a primitive (``stamp`` writes the
   wall time of its first execute to a file), with the manager idle and with N tasks running;
2. N concurrent tasks of ~30 nodes (``bench_tree``: 4 parallel groups of 6 spinning primitives; 30 nodes with the
   root) at the manager's tick rate: the achieved rate from ``~tick_rate``, and the manager's CPU (user + system
   time of its process from ``/proc/<pid>/stat``, in % of one core), with a ``~monitor`` subscriber (as a GUI) and
   without.

Usage::

    source ~/.cache/skiros2/ws-*/env.sh
    python3 skiros2_skill/bench/bench_skill_manager.py            # --quick, --duration S, --tasks 10,20
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
import xmlrpc.client

HERE = os.path.dirname(os.path.abspath(__file__))
LIB = os.path.join(HERE, "..", "test", "integration", "lib")
MANAGER = "/bench_robot"


def p95(values):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]


def cpu_seconds(pid):
    """User + system CPU seconds of a process (and its threads)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def node_pid(name):
    import rosgraph

    uri = rosgraph.Master("/bench").lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/bench")
    return pid


class Bench:
    def __init__(self, args):
        self.args = args
        self.tmp = tempfile.mkdtemp(prefix="skiros2_bench_")

    # --- processes ------------------------------------------------------------------------------
    def start(self):
        from skiros2_common.testing import NodeProcess, RosMaster

        self.master = RosMaster(os.path.join(self.tmp, "ros_home")).start()
        os.environ.update({k: v for k, v in self.master.env.items()
                           if k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
        env = dict(self.master.env)
        env["PYTHONPATH"] = os.path.abspath(LIB) + os.pathsep + env.get("PYTHONPATH", "")
        workspace = os.path.join(self.tmp, "workspace")
        os.makedirs(workspace)
        self.wm = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                               f"_workspace_dir:={workspace}", "_verbose:=false"], env,
                              os.path.join(self.tmp, "wm.log")).start()
        import rospy

        rospy.init_node("bench", disable_signals=True)
        rospy.wait_for_service("/wm/get", 60)
        self.sm = NodeProcess(["rosrun", "skiros2_skill", "skill_manager_node", f"__name:={MANAGER[1:]}",
                               "_verbose:=false", f"_tick_rate:={self.args.rate}",
                               "_libraries_list:=[skiros2_skill_ros_test_lib]",
                               "_skill_list:=[stamp, spin, bench_tree]"], env,
                              os.path.join(self.tmp, "sm.log")).start()
        rospy.wait_for_service(MANAGER + "/get_skills", 60)
        self.pid = node_pid(MANAGER)

        # raw proxies and a ~tick_rate subscriber only: a SkillManagerInterface would subscribe to ~monitor
        from std_msgs.msg import Empty

        import skiros2_common.ros.utils as utils
        import skiros2_msgs.srv as srvs
        from skiros2_skill.ros.utils import SkillHolder

        res = rospy.ServiceProxy(MANAGER + "/get_skills", srvs.ResourceGetDescriptions)()
        self.skills = {s.name: SkillHolder(MANAGER, s.type, s.name, utils.deserializeParamMap(s.params))
                       for s in res.list}
        self.command = rospy.ServiceProxy(MANAGER + "/command", srvs.SkillCommand, persistent=True)
        self.ticks = []
        self.tick_sub = rospy.Subscriber(MANAGER + "/tick_rate", Empty, lambda _m: self.ticks.append(time.monotonic()),
                                         queue_size=1000)

    def stop(self):
        for p in (getattr(self, "sm", None), getattr(self, "wm", None)):
            if p is not None:
                p.stop()
        if getattr(self, "master", None) is not None:
            self.master.stop()

    # --- helpers --------------------------------------------------------------------------------
    def start_skill(self, name, **params):
        holder = self.skills[name].copy()
        for k, v in params.items():
            holder.ph[k].value = v
        import skiros2_msgs.srv as srvs

        req = srvs.SkillCommandRequest(author="bench", action="start", execution_id=-1, skills=[holder.toMsg()])
        t0 = time.time()
        res = self.command(req)
        t1 = time.time()
        if not res.ok:
            raise RuntimeError(f"{name} refused: {self.sm.output()[-2000:]}")
        return res.execution_id, t0, t1

    def preempt_all(self):
        import skiros2_msgs.srv as srvs

        self.command(srvs.SkillCommandRequest(author="bench", action="preempt", execution_id=-1))

    # --- 1. latency -----------------------------------------------------------------------------
    def latency(self, repeats):
        out, calls = [], []
        for i in range(repeats):
            path = os.path.join(self.tmp, f"stamp{i}")
            _, t0, t1 = self.start_skill("stamp", File=path)
            deadline = time.monotonic() + 5
            while not os.path.exists(path) and time.monotonic() < deadline:
                time.sleep(0.0005)
            time.sleep(0.002)
            with open(path) as f:
                stamp = float(f.read())
            out.append((stamp - t0) * 1000)
            calls.append((t1 - t0) * 1000)
            time.sleep(0.05 + 0.013 * (i % 3))  # not in phase with the ticker
        return out, calls

    # --- 2. concurrent tasks --------------------------------------------------------------------
    def concurrent(self, n, duration, with_monitor):
        import rospy

        import skiros2_msgs.msg as msgs

        sub = None
        received = [0, 0]  # messages, nodes in the last one
        if with_monitor:
            def on_msg(m, received=received):
                received[0] += 1
                received[1] = len(m.progress)

            sub = rospy.Subscriber(MANAGER + "/monitor", msgs.TreeProgress, on_msg, queue_size=1000)
            time.sleep(0.5)
        for _ in range(n):
            self.start_skill("bench_tree")
        time.sleep(1.5)  # let them all start and expand
        received[0] = 0
        c0, w0 = cpu_seconds(self.pid), time.monotonic()
        time.sleep(duration)
        c1, w1 = cpu_seconds(self.pid), time.monotonic()
        ticks = [t for t in list(self.ticks) if w0 <= t <= w1]
        msgs_received = received[0]
        rate = (len(ticks) - 1) / (ticks[-1] - ticks[0]) if len(ticks) > 1 else 0.0
        cpu = 100.0 * (c1 - c0) / (w1 - w0)
        self.preempt_all()
        time.sleep(0.5)
        if sub is not None:
            sub.unregister()
        return {"tasks": n, "rate": rate, "cpu": cpu,
                "monitor_msgs_per_s": msgs_received / (w1 - w0), "nodes": received[1]}

    def idle_cpu(self, duration):
        c0, w0 = cpu_seconds(self.pid), time.monotonic()
        time.sleep(duration)
        return 100.0 * (cpu_seconds(self.pid) - c0) / (time.monotonic() - w0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs")
    parser.add_argument("--duration", type=float, default=None, help="seconds per concurrency measurement")
    parser.add_argument("--tasks", default="1,10,20", help="numbers of concurrent tasks (default 1,10,20)")
    parser.add_argument("--rate", type=float, default=25.0, help="the manager's tick rate (default 25)")
    parser.add_argument("--repeats", type=int, default=None, help="start-latency samples")
    args = parser.parse_args()
    duration = args.duration or (3.0 if args.quick else 10.0)
    repeats = args.repeats or (10 if args.quick else 40)
    bench = Bench(args)
    try:
        bench.start()
        print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; manager {MANAGER} pid "
              f"{bench.pid} at {args.rate:g} Hz")
        print(f"idle manager CPU: {bench.idle_cpu(2.0):.1f} % of a core")
        lat, calls = bench.latency(repeats)
        print(f"start latency, idle manager (command call -> first execute), {repeats} samples: median "
              f"{statistics.median(lat):.1f} ms, p95 {p95(lat):.1f} ms, max {max(lat):.1f} ms (the service call "
              f"itself: median {statistics.median(calls):.1f} ms)")
        busy_ids = [bench.start_skill("bench_tree")[0] for _ in range(10)]
        time.sleep(1.0)
        lat, calls = bench.latency(repeats)
        print(f"start latency, 10 tasks of 30 nodes running: median {statistics.median(lat):.1f} ms, "
              f"p95 {p95(lat):.1f} ms, max {max(lat):.1f} ms (service call median {statistics.median(calls):.1f} ms)")
        bench.preempt_all()
        time.sleep(0.5)
        del busy_ids
        for n in [int(x) for x in args.tasks.split(",") if x]:
            for with_monitor in (False, True):
                r = bench.concurrent(n, duration, with_monitor)
                print(f"{n:3d} tasks x 30 nodes, {'with' if with_monitor else 'no  '} ~monitor subscriber: "
                      f"{r['rate']:.1f} Hz (target {args.rate:g}), manager CPU {r['cpu']:.0f} % of a core"
                      + (f", {r['monitor_msgs_per_s']:.0f} TreeProgress msgs/s of {r['nodes']} nodes"
                         if with_monitor else "") + f" (load average {os.getloadavg()[0]:.1f})")
    finally:
        bench.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
