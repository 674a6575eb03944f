#!/usr/bin/env python3
"""CPU cost of publishing world-model elements on tf at 25 Hz: AauSpatialReasoner vs the original's way.

Usage (in the workspace environment, from anywhere; starts its own roscore on a free port):

    python3 bench_tf.py                       # modes batched and per-element, 100 and 1000 elements
    python3 bench_tf.py --modes server --sizes 100 1000 --seconds 10
    python3 bench_tf.py --json results.json

Modes (each size runs in a fresh process, so rospy starts clean):

- ``batched``: this package's reasoner hosted by the scene store (skiros2_world_model.core.WorldModel) in one
  process, its loop thread publishing every frame in one TFMessage per cycle.
- ``per-element``: the original SkiROS2's loop, re-enacted: every cycle builds each element's TransformStamped
  from its properties (``getData(":TransformMsg")``) and calls ``sendTransform`` once per element, with a
  standard tf2 ``TransformListener`` (which decodes the node's own frames) in the same process.
- ``server``: the real world model server node (``rosrun skiros2_world_model world_model_server_node`` with
  ``_reasoners_pkgs:=[skiros2_std_reasoners]``), measured from outside (whole process); the elements are added
  through ``/wm/modify``. Size 0 gives the server's idle cost.

A separate subscriber process counts the /tf messages and frames it receives (so publishing is real: rospy
serializes only when someone listens). CPU% is utime+stime over the window divided by wall time: ``loop`` is
the publishing thread alone, ``process`` the whole node (rospy's threads included).
"""

import argparse
import json
import os
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CLK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid, tid=None):
    """utime + stime of a process (or one of its threads) in seconds, from /proc."""
    path = f"/proc/{pid}/task/{tid}/stat" if tid else f"/proc/{pid}/stat"
    with open(path) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


# --- subscriber child -----------------------------------------------------------------------------

def run_counter(seconds):
    """Counts /tf messages and frames (the array length, read without decoding) and prints JSON."""
    import struct

    import rospy
    from rospy.msg import AnyMsg
    rospy.init_node("bench_tf_counter", anonymous=True)
    stats = {"messages": 0, "frames": 0, "first": None, "last": None}
    lock = threading.Lock()

    def on_tf(raw):
        n = struct.unpack_from("<I", raw._buff, 0)[0]
        now = time.monotonic()
        with lock:
            stats["messages"] += 1
            stats["frames"] += n
            stats["first"] = stats["first"] or now
            stats["last"] = now

    rospy.Subscriber("/tf", AnyMsg, on_tf, queue_size=None, buff_size=1 << 24)
    print("READY", flush=True)
    sys.stdin.readline()                 # "START"
    with lock:
        stats.update(messages=0, frames=0, first=None, last=None)
    t0 = time.monotonic()
    sys.stdin.readline()                 # "STOP"
    wall = time.monotonic() - t0
    with lock:
        span = (stats["last"] - stats["first"]) if stats["messages"] > 1 else 0.0
        out = {"messages": stats["messages"], "frames": stats["frames"], "wall": wall, "span": span}
    print(json.dumps(out), flush=True)


# --- publisher children ---------------------------------------------------------------------------

def make_elements(n):
    from skiros2_common.core.world_element import Element
    out = []
    for i in range(n):
        e = Element("skiros:Product", f"bench{i}")
        e.setData(":Position", [0.01 * i, 0.5, 0.2])
        e.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
        e.setData(":Size", [0.1, 0.1, 0.1])
        e.setProperty("skiros:Weight", 0.5)
        out.append(e)
    return out


def owl_dir():
    import rospkg
    try:
        return os.path.join(rospkg.RosPack().get_path("skiros2"), "owl")
    except rospkg.ResourceNotFound:
        return os.path.join(HERE, "..", "..", "..", "skiros2", "skiros2", "owl")


def run_batched(n, seconds, warmup):
    import rospy

    from skiros2_common.core.world_element import reasoners
    from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner
    from skiros2_world_model.core.ontology import Ontology
    from skiros2_world_model.core.world_model import WorldModel

    rospy.init_node("bench_tf_batched", anonymous=True)
    onto = Ontology()
    onto.load_directory(owl_dir())
    wm = WorldModel(onto)
    r = AauSpatialReasoner()
    reasoners.register(r)
    wm.add_reasoner(r)
    wm.reset()
    wm.add_elements(make_elements(n), "bench")
    r.execute()
    return measure(lambda: r._thread.native_id, seconds, warmup, stop=r.stop)


def run_per_element(n, seconds, warmup):
    """The original's publishing loop, re-enacted (see the module docstring)."""
    import rospy
    import tf2_ros

    from skiros2_common.core.world_element import reasoners
    from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner

    rospy.init_node("bench_tf_per_element", anonymous=True)
    r = AauSpatialReasoner(tf=object())
    reasoners.register(r)
    elements = make_elements(n)
    for i, e in enumerate(elements):
        e.id = f"skiros:Product-{i + 1}"
        e.setProperty("skiros:FrameId", e.id)
        e.setProperty("skiros:BaseFrameId", "map")
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)  # noqa: F841 - decodes our own frames, as the original's does
    broadcaster = tf2_ros.TransformBroadcaster()
    stop = threading.Event()
    native = {}

    def loop():
        native["id"] = threading.get_native_id()
        rate = rospy.Rate(25)
        while not stop.is_set() and not rospy.is_shutdown():
            for e in elements:
                t = r.getData(e, ":TransformMsg")
                t.header.stamp = rospy.Time.now()
                broadcaster.sendTransform(t)
            rate.sleep()

    th = threading.Thread(target=loop, daemon=True)
    th.start()
    while "id" not in native:
        time.sleep(0.01)
    return measure(lambda: native["id"], seconds, warmup, stop=stop.set)


def measure(tid_fn, seconds, warmup, stop, pid=None):
    time.sleep(warmup)
    pid = pid or os.getpid()
    tid = tid_fn() if tid_fn else None
    print("READY", flush=True)
    sys.stdin.readline()                 # "START"
    t0 = time.monotonic()
    c0 = cpu_seconds(pid)
    l0 = cpu_seconds(pid, tid) if tid else None
    time.sleep(seconds)
    wall = time.monotonic() - t0
    c1 = cpu_seconds(pid)
    l1 = cpu_seconds(pid, tid) if tid else None
    stop()
    return {"process_cpu": 100.0 * (c1 - c0) / wall,
            "loop_cpu": None if tid is None else 100.0 * (l1 - l0) / wall, "wall": wall}


def run_server(n, seconds, warmup):
    """The real world model server node, measured from outside."""
    import rospy

    import skiros2_msgs.srv as srvs
    from skiros2_common.ros.utils import element2msg
    rospy.init_node("bench_tf_client", anonymous=True)
    import tempfile
    workspace = tempfile.mkdtemp(prefix="bench_tf_ws_")
    cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", "_journal:=false",
           "_reasoners_pkgs:=[skiros2_std_reasoners]", f"_workspace_dir:={workspace}"]
    log = open(os.path.join(workspace, "wm.log"), "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(cmd, env=dict(os.environ), stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        rospy.wait_for_service("/wm/get", timeout=60)  # advertised last
        modify = rospy.ServiceProxy("/wm/modify", srvs.WmModify, persistent=True)
        elements = make_elements(n)
        for e in elements:
            e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        for i in range(0, n, 100):
            req = srvs.WmModifyRequest(author="bench", action="add", context="scene",
                                       elements=[element2msg(e) for e in elements[i:i + 100]])
            modify(req)
        return measure(None, seconds, warmup, stop=lambda: None, pid=proc.pid)
    finally:
        import signal
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        log.close()


CHILDREN = {"batched": run_batched, "per-element": run_per_element, "server": run_server}


# --- parent -----------------------------------------------------------------------------------------

def one_run(mode, n, seconds, warmup, env):
    counter = subprocess.Popen([sys.executable, __file__, "--child-counter", "--seconds", str(seconds)], env=env,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    pub = subprocess.Popen([sys.executable, __file__, "--child", mode, "--n", str(n), "--seconds", str(seconds),
                            "--warmup", str(warmup)], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                           text=True)
    try:
        for p in (counter, pub):
            line = p.stdout.readline()
            if line.strip() != "READY":
                raise RuntimeError(f"{mode} {n}: child did not start ({line!r})")
        counter.stdin.write("START\n")
        counter.stdin.flush()
        pub.stdin.write("START\n")
        pub.stdin.flush()
        result = json.loads(pub.stdout.readline())
        counter.stdin.write("STOP\n")
        counter.stdin.flush()
        counted = json.loads(counter.stdout.readline())
    finally:
        for p in (pub, counter):
            try:
                p.stdin.close()
            except OSError:
                pass
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
    # rates over the span between the first and the last message received (the window ends before the publisher)
    span = counted["span"] or 1.0
    rate = max(counted["messages"] - 1, 0) / span
    return dict(result, mode=mode, elements=n, msgs_per_s=rate, frames_per_s=rate * (
                    counted["frames"] / counted["messages"] if counted["messages"] else 0.0),
                frames_per_cycle=(counted["frames"] / counted["messages"]) if counted["messages"] else 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--modes", nargs="+", default=["batched", "per-element"], choices=sorted(CHILDREN))
    ap.add_argument("--sizes", nargs="+", type=int, default=[100, 1000])
    ap.add_argument("--seconds", type=float, default=10.0, help="measurement window per run (default 10)")
    ap.add_argument("--warmup", type=float, default=2.0, help="seconds before measuring (default 2)")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--child", choices=sorted(CHILDREN), help=argparse.SUPPRESS)
    ap.add_argument("--child-counter", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.child_counter:
        run_counter(args.seconds)
        return 0
    if args.child:
        result = CHILDREN[args.child](args.n, args.seconds, args.warmup)
        print(json.dumps(result), flush=True)
        os._exit(0)

    import tempfile

    from skiros2_common.testing import RosMaster
    master = RosMaster(tempfile.mkdtemp(prefix="bench_tf_")).start()
    results = []
    try:
        for mode in args.modes:
            for n in args.sizes:
                r = one_run(mode, n, args.seconds, args.warmup, master.env)
                results.append(r)
                loop = "-" if r["loop_cpu"] is None else f"{r['loop_cpu']:.1f}"
                print(f"{mode:12s} {n:6d} elements: loop {loop:>6s} %  process {r['process_cpu']:6.1f} %  "
                      f"{r['msgs_per_s']:8.1f} msg/s  {r['frames_per_s']:8.0f} frames/s  "
                      f"{r['frames_per_cycle']:7.1f} frames/msg", flush=True)
    finally:
        master.stop()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
