"""The pybullet simulator node: ``rosrun skiros2_examples pybullet_sim _world:=<file>``.

One thread owns pybullet: it steps the simulation at 240 Hz, paced to ``~real_time_factor`` times wall time,
runs what ROS callbacks queued for it between steps, and publishes. ROS callbacks (actions, services) only queue
work and wait for it.

Parameters:
  ~world               the world file (YAML; a name without folder is looked up in skiros2_examples/worlds;
                       default pick_place.yaml)
  ~real_time_factor    1.0: simulated time runs as fast as wall time; 2.0 twice as fast; 0: as fast as possible
  ~gui                 false; true: pybullet's window (needs a display)
  ~hard_force_limit    60.0 N at the wrist: an arm motion that passes it stops and aborts
  ~enabled_obstacles   the obstacles to put in place (default: those the world file enables), e.g. [board]
  ~joint_state_rate    100 Hz; ~tf_rate 30 Hz (objects' frames); ~wrench_rate 100 Hz
  /use_sim_time        when true, the node publishes /clock (simulated time) and stamps with it

Publishes: /<robot>/joint_states, /<robot>/arm/wrench (see robot_driver), /tf (objects and obstacles, in map),
/tf_static (workstation tops, containers), /clock (with use_sim_time), ~measured_real_time_factor
(std_msgs/Float64, every 2 s). Sets /<robot>/robot_description. Actions per robot: /<robot>/move_base,
/<robot>/arm/move_to, /<robot>/arm/move_joints, /<robot>/gripper/command. Services: ~reset (std_srvs/Trigger:
the world as at start), ~set_object_pose (skiros2_examples/SetObjectPose), /<robot>/arm/zero_wrench.
"""

import os
import threading
import time
import traceback

import rospy
import tf2_ros
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from std_srvs.srv import Trigger, TriggerResponse

from skiros2_examples.srv import SetObjectPose, SetObjectPoseResponse

from ..core.pacing import Pacer, RateLimiter
from ..core.work_queue import WorkQueue
from ..core.world import WorldError, load_world
from .conversions import MAP_FRAMES, pose_from_msg, transform_stamped
from .robot_driver import RobotDriver

__all__ = ["SimNode", "main", "world_path"]

START_TIMEOUT = 60.0
"""Seconds the node waits for the simulation to be built."""


def world_path(name):
    """``name`` as given if it is a path that exists, else ``skiros2_examples/worlds/<name>``."""
    if os.path.isfile(name) or os.sep in name:
        return name
    import rospkg

    return os.path.join(rospkg.RosPack().get_path("skiros2_examples"), "worlds", name)


class SimNode:
    """The node; ``start()`` builds the simulation (on its own thread) and serves it; ``shutdown()`` stops it."""

    def __init__(self):
        self.world_file = world_path(rospy.get_param("~world", "pick_place.yaml"))
        self.factor = float(rospy.get_param("~real_time_factor", 1.0))
        self.gui = bool(rospy.get_param("~gui", False))
        self.hard_force_limit = float(rospy.get_param("~hard_force_limit", 60.0))
        self.enabled_obstacles = rospy.get_param("~enabled_obstacles", None)
        self.rates = {key: float(rospy.get_param(f"~{key}_rate", default))
                      for key, default in (("joint_state", 100.0), ("tf", 30.0), ("wrench", 100.0))}
        self.sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.world = load_world(self.world_file)
        self.queue = WorkQueue()
        self.pacer = Pacer(self.factor)
        self.sim = None
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._failure = None
        self._static_due = True
        self.drivers = {r.name: RobotDriver(r.name, self.queue, self.stamp, self.hard_force_limit)
                        for r in self.world.robots}
        self.tf = tf2_ros.TransformBroadcaster()
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10) if self.sim_time else None
        self.rtf_pub = rospy.Publisher("~measured_real_time_factor", Float64, queue_size=1, latch=True)
        self._thread = threading.Thread(target=self._run, name="pybullet", daemon=True)
        self._services = []

    # --- life cycle --------------------------------------------------------------------------------
    def start(self):
        """Builds the simulation and starts serving it. Raises RuntimeError when the simulation cannot be built."""
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT) or self._failure is not None:
            self._stop.set()
            raise RuntimeError(self._failure or f"the simulation was not built within {START_TIMEOUT:.0f} s")
        for name, driver in self.drivers.items():
            driver.start(self.sim.urdfs[name])
        self._services = [rospy.Service("~reset", Trigger, self._reset),
                          rospy.Service("~set_object_pose", SetObjectPose, self._set_object_pose)]
        mode = "as fast as possible" if self.factor == 0 else f"at {self.factor:g}x real time"
        rospy.loginfo(f"{rospy.get_name()}: world {self.world_file}: {len(self.world.robots)} robot(s) "
                      f"({', '.join(self.drivers)}), {len(self.world.workstations)} workstations, "
                      f"{len(self.world.containers())} containers, {len(self.world.objects())} objects; "
                      f"stepping {mode}{', publishing /clock' if self.sim_time else ''}")
        return self

    def shutdown(self):
        self._stop.set()
        self._thread.join(5.0)
        for service in self._services:
            service.shutdown()
        for driver in self.drivers.values():
            driver.shutdown()

    def stamp(self):
        """The time stamp of now: simulated time with ``/use_sim_time``, else ROS (wall) time."""
        if self.sim_time:
            return rospy.Time.from_sec(self.sim.time if self.sim is not None else 0.0)
        return rospy.Time.now()

    # --- the simulation's thread ---------------------------------------------------------------------
    def _run(self):
        from ..core.simulation import Simulation

        try:
            self.sim = Simulation(self.world, gui=self.gui, hard_force_limit=self.hard_force_limit,
                                  enabled_obstacles=self.enabled_obstacles)
        except Exception as exc:
            self._failure = f"cannot build the simulation of {self.world_file}: {type(exc).__name__}: {exc}"
            if not isinstance(exc, (ValueError, OSError)):
                self._failure += "\n" + traceback.format_exc()
            self._ready.set()
            return
        self._ready.set()
        limits = {key: RateLimiter(rate) for key, rate in self.rates.items()}
        clock_limit = RateLimiter(500.0)
        rtf_time = time.monotonic()
        sim = self.sim
        try:
            while not self._stop.is_set() and not rospy.is_shutdown():
                if self.queue.run_pending(sim):
                    self._static_due = True
                sim.step()
                t = sim.time
                stamp = self.stamp()
                if self.clock_pub is not None and clock_limit.due(t):
                    self.clock_pub.publish(Clock(clock=stamp))
                if limits["joint_state"].due(t):
                    for name, driver in self.drivers.items():
                        driver.publish_joints(sim.robots[name], stamp)
                if limits["wrench"].due(t):
                    for name, driver in self.drivers.items():
                        driver.publish_wrench(sim.robots[name], stamp)
                if limits["tf"].due(t):
                    self.tf.sendTransform([transform_stamped(pose, "map", name, stamp)
                                           for name, pose in sim.moving_frames()])
                if self._static_due:
                    self._static_due = False
                    self.tf_static.sendTransform([transform_stamped(pose, "map", name, stamp)
                                                  for name, pose in sim.fixed_frames()])
                if time.monotonic() - rtf_time >= 2.0 and self.pacer.measured:
                    rtf_time = time.monotonic()
                    self.rtf_pub.publish(Float64(self.pacer.measured))
                self.pacer.pace(t)
                time.sleep(0)  # lets the ROS threads run between steps when unpaced
        except Exception as exc:  # a bug: say so, and stop the node rather than serve a dead simulation
            rospy.logfatal(f"{rospy.get_name()}: the simulation failed: {type(exc).__name__}: {exc}\n"
                           f"{traceback.format_exc()}")
            rospy.signal_shutdown("simulation failed")
        finally:
            self.queue.fail_pending("the simulation stopped")
            sim.close()

    # --- services ------------------------------------------------------------------------------------
    def _reset(self, _req):
        try:
            self.queue.submit(lambda sim: sim.reset()).result(10.0)
        except Exception as exc:  # the simulation stopped
            return TriggerResponse(False, f"reset failed: {exc}")
        rospy.loginfo(f"{rospy.get_name()}: world reset to its start")
        return TriggerResponse(True, "the world is as at start")

    def _set_object_pose(self, req):
        frame = req.pose.header.frame_id.lstrip("/")
        if frame not in MAP_FRAMES:
            return SetObjectPoseResponse(False, f"the pose must be in map (or world), not '{frame}'")
        try:
            pose = pose_from_msg(req.pose.pose)
            self.queue.submit(lambda sim: sim.set_pose(req.name, pose)).result(10.0)
        except (KeyError, ValueError) as exc:
            message = exc.args[0] if exc.args else str(exc)
            rospy.logwarn(f"{rospy.get_name()}: set_object_pose {req.name}: {message}")
            return SetObjectPoseResponse(False, message)
        except Exception as exc:  # the simulation stopped
            return SetObjectPoseResponse(False, f"set_object_pose failed: {exc}")
        (x, y, z), _ = pose
        rospy.loginfo(f"{rospy.get_name()}: {req.name} put at ({x:.3f}, {y:.3f}, {z:.3f})")
        return SetObjectPoseResponse(True, f"{req.name} is at ({x:.3f}, {y:.3f}, {z:.3f}) in map")


def main(argv=None):
    """The node's entry point (``nodes/pybullet_sim``)."""
    import sys

    from skiros2_common.ros.node_main import run_node
    from skiros2_common.tools.node_help import exit_if_help

    exit_if_help("rosrun skiros2_examples pybullet_sim [_world:=FILE] [_real_time_factor:=1.0] [_gui:=false] ...",
                 __doc__, argv)
    return run_node("pybullet_sim", lambda stop: SimNode().start(), argv=argv or sys.argv,
                    expected=(WorldError, RuntimeError), tag="pybullet_sim")
