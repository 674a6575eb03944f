#!/usr/bin/env python3
"""Benchmark of the world model server through its ROS services (issue 3, item 9).

Starts its own roscore (skiros2_common.testing.RosMaster), the world model server (rosrun, node /wm) and a
"floor" server (this file with --floor-server, node /floor) that answers the same services with the same
messages, fetched once from /wm and returned as they are: the floor is what transport and (de)serialization
alone cost. Everything is stopped by PID at the end.

The element is the one the original was measured with: a skiros:Product with a label, skiros:Weight,
skiros:SizeX/Y/Z floats and skiros:ContainerState string, contained by skiros:Scene-0. Clients use persistent
proxies and pre-built requests; the figures are round-trip times seen by the client.

Usage (from the repository root, in the environment of skiros2/skiros2/scripts/setup.sh):
    python3 skiros2_world_model/bench/bench_world_model.py [--sizes 100 1000 5000] [--reps 300] [--quick]
"""

from __future__ import annotations

import argparse
import gc
import json
import multiprocessing
import os
import shutil
import statistics
import sys
import tempfile
import time

SCENE = "skiros:Scene-0"
UPSTREAM = {  # the original SkiROS2, measured on this machine with the same kind of client (issue 3)
    ("resolve by type", 1000): "98", ("resolve by type", 5000): "548",
    ("resolve by type+label", 1000): "40", ("resolve by type+label", 5000): "195",
    ("add", 5000): "7.4", ("get_recursive Scene-0", 5000): "815",
}


def product(label):
    from skiros2_common.core.world_element import Element

    e = Element("skiros:Product", label)
    e.setProperty("skiros:Weight", 1.5)
    for axis in "XYZ":
        e.setProperty("skiros:Size" + axis, 0.1)
    e.setProperty("skiros:ContainerState", "Empty")
    e.addRelation(SCENE, "skiros:contain", "-1")
    return e


class Proxies:
    """Persistent proxies to the services of one server (``/wm`` or ``/floor``)."""

    def __init__(self, ns):
        import rospy

        import skiros2_msgs.srv as srvs

        rospy.wait_for_service(f"{ns}/get", timeout=30.0)
        self.get = rospy.ServiceProxy(f"{ns}/get", srvs.WmGet, persistent=True)
        self.modify = rospy.ServiceProxy(f"{ns}/modify", srvs.WmModify, persistent=True)
        self.query_relations = rospy.ServiceProxy(f"{ns}/scene/query_relations", srvs.WmQueryRelations,
                                                  persistent=True)
        self.load_and_save = rospy.ServiceProxy(f"{ns}/load_and_save", srvs.WoLoadAndSave, persistent=True)


class Requests:
    """Pre-built requests for every measured operation (the same for the server and the floor)."""

    def __init__(self, sample_id, sample_label):
        import skiros2_msgs.msg as msgs
        import skiros2_msgs.srv as srvs
        from skiros2_common.core.world_element import Element
        from skiros2_common.ros.utils import element2msg

        self.new = element2msg(product("bench-new"))
        sample = product(sample_label)
        sample._id = sample_id
        self.sample_msg = element2msg(sample)
        self.get = srvs.WmGetRequest(action="get", context="scene", element=msgs.WmElement(id=sample_id))
        self.resolve_type = srvs.WmGetRequest(action="resolve", context="scene",
                                              element=element2msg(Element("skiros:Product")))
        self.resolve_label = srvs.WmGetRequest(action="resolve", context="scene",
                                               element=element2msg(Element("skiros:Product", sample_label)))
        self.recursive = srvs.WmGetRequest(action="get_recursive", context="scene", element=msgs.WmElement(id=SCENE),
                                           relation_filter="skiros:sceneProperty", type_filter="")
        self.pair = msgs.Relation(subjectId=SCENE, predicate="skiros:contain", objectId=sample_id)
        self.all = msgs.Relation(subjectId=SCENE, predicate="skiros:sceneProperty", objectId="")

    def add(self):
        import skiros2_msgs.srv as srvs

        return srvs.WmModifyRequest(author="bench", action="add", context="scene", elements=[self.new])

    def update(self):
        import skiros2_msgs.srv as srvs

        return srvs.WmModifyRequest(author="bench", action="update", context="scene", elements=[self.sample_msg])

    @staticmethod
    def remove(msg):
        import skiros2_msgs.srv as srvs

        return srvs.WmModifyRequest(author="bench", action="remove", context="scene", elements=[msg])


def _loop(fn, n):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    return times


def paired(calls, reps, chunk=25, warmup=3):
    """Round trips in ms of each callable of ``calls`` ({name: fn}), measured in alternating chunks so that both
    servers see the same machine load. The client's garbage collector is held during the loops (the same for
    both: a collection pass over the client's objects is no part of what a server costs)."""
    for fn in calls.values():
        for _ in range(min(warmup, reps)):
            fn()
    times = {name: [] for name in calls}
    gc.collect()
    gc.disable()
    try:
        done = 0
        while done < reps:
            n = min(chunk, reps - done)
            for name, fn in calls.items():
                times[name] += _loop(fn, n)
            done += n
    finally:
        gc.enable()
    return times


def stats(times):
    ordered = sorted(times)
    p95 = ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]
    return statistics.median(ordered), p95


# --- the floor server ----------------------------------------------------------------------------------------------

def floor_server():
    """Node /floor: the services of /wm answering the messages /wm gave for the same requests (fetched on /floor/prime)."""
    import rospy
    from std_srvs.srv import Trigger, TriggerResponse

    import skiros2_msgs.srv as srvs

    rospy.init_node("floor")
    answers = {}

    def prime(_req):
        sample = rospy.get_param("/bench/sample_id")
        label = rospy.get_param("/bench/sample_label")
        wm = Proxies("/wm")
        r = Requests(sample, label)
        answers["get"] = wm.get(r.get)
        answers["resolve_type"] = wm.get(r.resolve_type)
        answers["resolve_label"] = wm.get(r.resolve_label)
        answers["get_recursive"] = wm.get(r.recursive)
        answers["update"] = wm.modify(r.update())
        added = wm.modify(r.add())
        answers["add"] = added
        wm.modify(r.remove(added.elements[0]))
        answers["pair"] = wm.query_relations(r.pair)
        answers["all"] = wm.query_relations(r.all)
        gc.collect()
        gc.freeze()  # as the world model server does with its long-lived objects
        return TriggerResponse(success=True, message=f"{len(answers['get_recursive'].elements)} elements")

    def get(req):
        if req.action == "resolve":
            return answers["resolve_label" if req.element.label else "resolve_type"]
        return answers[req.action]

    def modify(req):
        if req.action in ("remove", "remove_recursive"):
            return srvs.WmModifyResponse(elements=req.elements)
        return answers[req.action]

    def query_relations(req):
        return answers["all" if not req.relation.objectId else "pair"]

    rospy.Service("~prime", Trigger, prime)
    rospy.Service("~get", srvs.WmGet, get)
    rospy.Service("~modify", srvs.WmModify, modify)
    rospy.Service("~scene/query_relations", srvs.WmQueryRelations, query_relations)
    rospy.spin()


# --- concurrent clients ------------------------------------------------------------------------------------------------

def _client_loop(ns, seconds, start_at, queue):
    import rospy

    rospy.init_node(f"bench_client_{os.getpid()}", anonymous=True, disable_signals=True)
    p = Proxies(ns)
    r = Requests(rospy.get_param("/bench/sample_id"), rospy.get_param("/bench/sample_label"))
    add, update = r.add(), r.update()
    calls = 0
    while time.time() < start_at:
        time.sleep(0.001)
    end = start_at + seconds
    while time.time() < end:
        added = p.modify(add).elements[0]
        update.elements = [added]
        p.modify(update)
        p.modify(r.remove(added))
        calls += 3
    queue.put(calls)


def throughput(ns, clients=4, seconds=5.0, env=None):
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    start_at = time.time() + 3.0
    procs = [ctx.Process(target=_client_loop, args=(ns, seconds, start_at, queue)) for _ in range(clients)]
    for p in procs:
        p.start()
    total = sum(queue.get(timeout=seconds + 60) for _ in procs)
    for p in procs:
        p.join(10)
    return total / seconds


def measure(size, r, wm, floor, reps, many):
    """Rows (size, operation, server, median ms, p95 ms) of every operation on both servers."""
    rows = []
    servers = (("wm", wm), ("floor", floor))
    ops = [
        ("get", lambda p: p.get(r.get), reps),
        ("update", lambda p: p.modify(r.update()), reps),
        ("resolve by type+label", lambda p: p.get(r.resolve_label), reps),
        ("query_relations pair", lambda p: p.query_relations(r.pair), reps),
        ("resolve by type", lambda p: p.get(r.resolve_type), many),
        ("query_relations Scene-0 to all", lambda p: p.query_relations(r.all), many),
        ("get_recursive Scene-0", lambda p: p.get(r.recursive), many),
    ]
    for name, fn, n in ops:
        times = paired({who: (lambda p=p, fn=fn: fn(p)) for who, p in servers}, n, chunk=25 if n > 50 else 5)
        rows += [(size, name, who, *stats(times[who])) for who, _ in servers]
    # add then remove what was added, in alternating chunks
    add_req = r.add()
    added = {who: [] for who, _ in servers}
    t_add = {who: [] for who, _ in servers}
    t_rm = {who: [] for who, _ in servers}
    gc.collect()
    gc.disable()
    try:
        for _ in range(0, reps, 25):
            for who, p in servers:
                t_add[who] += _loop(lambda p=p, a=added[who]: a.append(p.modify(add_req).elements[0]), 25)
            for who, p in servers:
                t_rm[who] += _loop(lambda p=p, a=added[who]: p.modify(r.remove(a.pop())), 25)
    finally:
        gc.enable()
    rows += [(size, "add", who, *stats(t_add[who])) for who, _ in servers]
    rows += [(size, "remove", who, *stats(t_rm[who])) for who, _ in servers]
    return rows


# --- main -----------------------------------------------------------------------------------------------------------

def cached_get_element_us(eid, n=2000):
    """Microseconds per ``WorldModelInterface.get_element``: warm cache, and through the service."""
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    cached = WorldModelInterface("wm_bench_cache", make_cache=True)
    plain = WorldModelInterface("wm_bench_plain")
    deadline = time.monotonic() + 10.0
    while eid not in cached.cache and time.monotonic() < deadline:   # warm: the first get fills the cache
        cached.get_element(eid)
        time.sleep(0.05)
    out = {}
    for name, wmi, reps in (("cache", cached, n), ("service", plain, n // 10)):
        t = time.perf_counter()
        for _ in range(reps):
            wmi.get_element(eid)
        out[name] = (time.perf_counter() - t) / reps * 1e6
    return out


def peak_rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def start_server(env, ws, journal, log_path, fsync=False):
    from skiros2_common.testing import NodeProcess

    return NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                        f"_workspace_dir:={ws}", f"_journal_dir:={journal}", "_reasoners_pkgs:=[]",
                        "_verbose:=false", f"_journal_fsync:={'true' if fsync else 'false'}"], env, log_path).start()


def journal_cost(env, ws, tmp, reps):
    """Median and p95 (ms) of an add with the journal flushed to the OS (default) and synced to disk (fsync)."""
    import skiros2_msgs.srv as srvs
    from skiros2_common.ros.utils import element2msg

    found = {}
    for fsync in (False, True):
        proc = start_server(env, ws, os.path.join(tmp, f"journal-fsync-{fsync}"), os.path.join(tmp, "fsync.log"),
                            fsync)
        try:
            wm = Proxies("/wm")
            request = srvs.WmModifyRequest(author="bench", action="add", context="scene",
                                           elements=[element2msg(product("fsync"))])
            times = []
            for _ in range(reps):
                t = time.perf_counter()
                wm.modify(request)
                times.append((time.perf_counter() - t) * 1000)
            times.sort()
            found[fsync] = (statistics.median(times), times[int(0.95 * (len(times) - 1))])
        finally:
            proc.stop()
    return found


def startup_time(env, ws, journal, tmp):
    """Seconds from spawning the server to its first answer of /wm/get."""
    import rospy

    import skiros2_msgs.msg as msgs
    import skiros2_msgs.srv as srvs

    t = time.perf_counter()
    proc = start_server(env, ws, journal, os.path.join(tmp, "startup.log"))
    try:
        while True:
            try:
                rospy.wait_for_service("/wm/get", timeout=0.02)
                rospy.ServiceProxy("/wm/get", srvs.WmGet)(action="get", context="scene",
                                                         element=msgs.WmElement(id=SCENE))
                break
            except (rospy.ROSException, rospy.ServiceException):
                if time.perf_counter() - t > 60:
                    raise RuntimeError("the server did not answer within 60 s") from None
        return time.perf_counter() - t
    finally:
        proc.stop()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 5000])
    parser.add_argument("--reps", type=int, default=300, help="calls per single-element operation")
    parser.add_argument("--many-reps", type=int, default=15, help="calls per many-element operation")
    parser.add_argument("--seconds", type=float, default=5.0, help="duration of the throughput run")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument("--floor-server", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.floor_server:
        return floor_server()
    if args.quick:
        args.reps, args.many_reps, args.seconds = 50, 3, 2.0

    import rospy
    from std_srvs.srv import Trigger

    import skiros2_msgs.srv as srvs
    from skiros2_common.core.world_element import Element
    from skiros2_common.ros.utils import element2msg
    from skiros2_common.testing import NodeProcess, RosMaster

    tmp = tempfile.mkdtemp(prefix="wm_bench_")
    ws = os.path.join(tmp, "ws")
    os.makedirs(ws)
    master = RosMaster(os.path.join(tmp, "ros_home")).start()
    env = master.env
    os.environ.update({k: v for k, v in env.items() if k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    procs = []
    results = {"rows": [], "machine": os.uname().nodename, "cpus": os.cpu_count(), "load_before": os.getloadavg()}
    try:
        rospy.init_node("wm_bench", disable_signals=True)
        startups = [startup_time(env, ws, os.path.join(tmp, f"journal-startup-{i}"), tmp) for i in range(5)]
        server = start_server(env, ws, os.path.join(tmp, "journal"), os.path.join(tmp, "wm.log"))
        procs.append(server)
        wm = Proxies("/wm")
        floor = NodeProcess([sys.executable, os.path.abspath(__file__), "--floor-server"], env,
                            os.path.join(tmp, "floor.log")).start()
        procs.append(floor)
        floor_proxies = Proxies("/floor")
        rows = []
        fill = 0
        for size in args.sizes:
            # grow the scene to `size` elements (Scene-0 included) in batches
            while fill + 1 < size:
                batch = min(100, size - 1 - fill)
                msgs_ = [element2msg(product(f"fill-{fill + i}")) for i in range(batch)]
                wm.modify(srvs.WmModifyRequest(author="bench", action="add", context="scene", elements=msgs_))
                fill += batch
            sample_label = f"fill-{fill // 2}"
            sample_id = wm.get(srvs.WmGetRequest(action="resolve", context="scene", element=element2msg(
                Element("skiros:Product", sample_label)))).elements[0].id
            rospy.set_param("/bench/sample_id", sample_id)
            rospy.set_param("/bench/sample_label", sample_label)
            rospy.wait_for_service("/floor/prime", timeout=30.0)
            rospy.ServiceProxy("/floor/prime", Trigger)()
            many = args.many_reps if size >= 1000 else max(args.many_reps, 50)
            rows += measure(size, Requests(sample_id, sample_label), wm, floor_proxies, args.reps, many)
            print(f"... {size} elements measured", file=sys.stderr)
        # throughput of 4 concurrent clients (add, update, remove loops)
        tput = {who: throughput(ns, 4, args.seconds) for who, ns in (("wm", "/wm"), ("floor", "/floor"))}
        # scene load of a Turtle file with the current scene (the largest size)
        save = srvs.WoLoadAndSaveRequest(action="save", filename="bench.turtle", context="scene")
        t = time.perf_counter()
        assert wm.load_and_save(save).ok
        save_s = time.perf_counter() - t
        load = srvs.WoLoadAndSaveRequest(action="load", filename="bench.turtle", context="scene")
        load_times = []
        for _ in range(3):
            t = time.perf_counter()
            assert wm.load_and_save(load).ok
            load_times.append(time.perf_counter() - t)
        cache_us = cached_get_element_us(sample_id)
        rss = peak_rss_mb(server.pid)
        ready = [line for line in server.output().splitlines() if "World model ready" in line]
        server.stop()
        fsync_ms = journal_cost(env, ws, tmp, max(50, args.reps // 3))
    finally:
        for p in reversed(procs):
            p.stop()
        master.stop()

    # --- report ---
    table = {}
    for size, name, who, med, p95 in rows:
        table.setdefault((name, size), {})[who] = (med, p95)
    names = ["get", "add", "update", "remove", "resolve by type+label", "query_relations pair", "resolve by type",
             "query_relations Scene-0 to all", "get_recursive Scene-0"]
    print(f"\nWorld model server benchmark ({results['cpus']} CPUs; ms, median / p95; floor = trivial server "
          "returning the same messages)\n")
    print("| operation | elements | wm median | wm p95 | floor median | floor p95 | wm - floor | wm / floor | "
          "original |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        for size in args.sizes:
            cell = table.get((name, size))
            if not cell:
                continue
            (wmed, wp95), (fmed, fp95) = cell["wm"], cell["floor"]
            print(f"| {name} | {size} | {wmed:.3f} | {wp95:.3f} | {fmed:.3f} | {fp95:.3f} | {wmed - fmed:+.3f} | "
                  f"{wmed / fmed:.2f} | {UPSTREAM.get((name, size), '')} |")
            results["rows"].append({"op": name, "size": size, "wm": cell["wm"], "floor": cell["floor"]})
    print(f"\n4 concurrent clients (add, update, remove): wm {tput['wm']:.0f} calls/s, floor {tput['floor']:.0f} "
          "calls/s (original: 196-329)")
    print(f"Scene of {args.sizes[-1]} elements: save {save_s:.2f} s, load {statistics.median(load_times):.2f} s "
          "(load_and_save round trip, median of 3)")
    print(f"Start-up to first answer: {statistics.median(startups):.2f} s (median of 5: "
          f"{', '.join(f'{s:.2f}' for s in startups)}); server log: {ready[0].split('] ', 1)[-1] if ready else '?'}")
    print(f"WorldModelInterface.get_element: {cache_us['cache']:.1f} us from the monitor-coherent cache, "
          f"{cache_us['service']:.1f} us through /wm/get")
    print(f"Peak RSS of the server: {rss:.0f} MB")
    print(f"add with the journal flushed to the OS: {fsync_ms[False][0]:.3f} ms median ({fsync_ms[False][1]:.3f} p95); "
          f"with ~journal_fsync:=true: {fsync_ms[True][0]:.3f} ms median ({fsync_ms[True][1]:.3f} p95)")
    print(f"Load average before / after: {results['load_before'][0]:.2f} / {os.getloadavg()[0]:.2f} "
          "(other processes on the machine skew every figure; the floor is measured alongside)")
    results.update(journal_add_ms={"flush": fsync_ms[False], "fsync": fsync_ms[True]}, throughput=tput, cache_get_element_us=cache_us, save_s=save_s, load_s=load_times, startup_s=startups, peak_rss_mb=rss)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
