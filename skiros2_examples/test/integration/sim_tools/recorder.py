"""Records what happens on the simulated robot while a use case runs, for the tests to judge afterwards.

    python3 recorder.py OUT.json ROBOT OBJECT [OBJECT ...]

On the master of ROS_MASTER_URI, until SIGINT/SIGTERM, it records (times are the recorder's wall clock, s):
  wrench    [t, |force|] of /<robot>/arm/wrench
  ticks     [t] of /<robot>/tick_rate (one per tick of the skill manager)
  progress  [t, task_id, label, state, code, message, tick] of /<robot>/monitor, when a node's state, code or
            message changes; tick counts the task's progress messages (one per tick of the task)
  held      {object: [t, distance to the tool]} at 20 Hz (tf: the object's frame in <robot>/panda_grasptarget, at
            the time of the object's last tf sample)
  where     {object: [t, x, y, z]} at 20 Hz (tf: the object's frame in map, its last sample)
and writes them as JSON when it stops. It prints "recording" once it is subscribed.
"""

import json
import math
import signal
import sys
import threading
import time

import rospy
import tf2_ros
from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import Empty

from skiros2_msgs.msg import TreeProgress


def main():
    out, robot, objects = sys.argv[1], sys.argv[2], sys.argv[3:]
    rospy.init_node("recorder", anonymous=True, disable_signals=True)
    lock = threading.Lock()
    data = {"wrench": [], "ticks": [], "progress": [], "held": {o: [] for o in objects},
            "where": {o: [] for o in objects}}
    seen = {}

    def on_wrench(msg):
        f = msg.wrench.force
        with lock:
            data["wrench"].append([time.monotonic(), math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)])

    def on_tick(_msg):
        with lock:
            data["ticks"].append(time.monotonic())

    ticks_of = {}

    def on_progress(msg):
        now = time.monotonic()
        with lock:
            if msg.progress:
                tick = ticks_of[msg.progress[0].task_id] = ticks_of.get(msg.progress[0].task_id, 0) + 1
            for p in msg.progress:
                key = (p.task_id, p.id)
                text = p.progress_message.splitlines()[0] if p.progress_message else ""
                if seen.get(key) != (p.state, p.progress_code, text):
                    seen[key] = (p.state, p.progress_code, text)
                    data["progress"].append([now, p.task_id, p.label, p.state, p.progress_code, text, tick])

    subs = [rospy.Subscriber(f"/{robot}/arm/wrench", WrenchStamped, on_wrench),
            rospy.Subscriber(f"/{robot}/tick_rate", Empty, on_tick),
            rospy.Subscriber(f"/{robot}/monitor", TreeProgress, on_progress, queue_size=50)]
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    print("recording", flush=True)
    while not stop.wait(0.05):
        now = time.monotonic()
        for o in objects:
            try:  # at the time of the object's last sample: the robot's links (100 Hz) are interpolated, not it
                stamp = buffer.get_latest_common_time("map", o)
                w = buffer.lookup_transform("map", o, stamp).transform.translation
                h = buffer.lookup_transform_full(f"{robot}/panda_grasptarget", stamp, o, stamp, "map",
                                                 rospy.Duration(0.1)).transform.translation
            except Exception:  # not on tf (yet)
                continue
            with lock:
                data["where"][o].append([now, w.x, w.y, w.z])
                data["held"][o].append([now, math.sqrt(h.x * h.x + h.y * h.y + h.z * h.z)])
    for s in subs:
        s.unregister()
    with lock, open(out, "w") as f:
        json.dump(data, f)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
