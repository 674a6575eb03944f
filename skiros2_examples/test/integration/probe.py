"""A ROS observer for the example tests, run as a child process on the example's own roscore.

The test process is a ROS node of the session's master (rospy allows one ``init_node`` per process), so what it
must see on an example's master is recorded by this script instead::

    python3 probe.py tf PREFIX            the /tf transforms of the frames whose name starts with PREFIX
    python3 probe.py monitor LABEL ...    the ~monitor progress of /test_robot's nodes with these labels,
                                          with their parameters (it switches the manager's debug mode on)

It prints ``READY`` once its subscriber is connected to the publisher (the world model server ``/wm``, or the
skill manager), records until its stdin is closed (or ``--max-time`` seconds pass), then prints the records as
one JSON list and exits 0.
"""

import argparse
import json
import sys
import threading
import time


def _tf(prefix, records, lock):
    import rospy
    from tf2_msgs.msg import TFMessage

    from skiros2_common.ros.graph import wait_for_subscription

    def on_tf(msg):
        now = time.monotonic()
        with lock:
            for t in msg.transforms:
                if t.child_frame_id.startswith(prefix):
                    v = t.transform.translation
                    records.append({"t": now, "frame": t.child_frame_id, "parent": t.header.frame_id,
                                    "xyz": [v.x, v.y, v.z]})

    sub = rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=1000)
    return wait_for_subscription(sub, "/wm", 30.0)


def _monitor(labels, records, lock):
    from skiros2_common.ros.utils import deserializeParamMap
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    def on_progress(msg):
        now = time.monotonic()
        with lock:
            for p in msg.progress:
                if p.label in labels:
                    params = {k: [getattr(v, "id", v) for v in param.values]
                              for k, param in deserializeParamMap(p.params).items()}
                    records.append({"t": now, "task": p.task_id, "label": p.label, "state": p.state,
                                    "code": p.progress_code, "msg": p.progress_message, "params": params})

    manager = SkillManagerInterface("/test_robot", "example_probe", timeout=30.0)
    manager.set_monitor_cb(on_progress)
    manager.set_debug(True)
    return manager.wait_for_monitor(30.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", choices=["tf", "monitor"])
    parser.add_argument("names", nargs="+", help="the frame prefix (tf) or the node labels (monitor)")
    parser.add_argument("--max-time", type=float, default=300.0)
    args = parser.parse_args()

    import rospy

    rospy.init_node("example_probe", anonymous=True, disable_signals=True)
    records, lock = [], threading.Lock()
    connected = _tf(args.names[0], records, lock) if args.what == "tf" else _monitor(set(args.names), records, lock)
    if not connected:
        print("NOT CONNECTED", flush=True)
        return 1
    print("READY", flush=True)
    closed = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.read(), closed.set()), daemon=True).start()
    closed.wait(args.max_time)
    with lock:
        print(json.dumps(records), flush=True)
    rospy.signal_shutdown("probe done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
