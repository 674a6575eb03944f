"""The ROS driver of one simulated robot: its action servers, joint states, wrench and wrench zeroing.

Names, in the robot's namespace ``/<robot>`` (the robot's name in the world file):

==========================  ===============================================  =======================================
name                        type                                             what
==========================  ===============================================  =======================================
``joint_states``            ``sensor_msgs/JointState``                       base (virtual x, y, yaw), arm, fingers
``move_base``               action ``move_base_msgs/MoveBase``               drive the base to a pose (x, y, yaw)
``arm/move_to``             action ``skiros2_examples/MoveArm``              the tool along a straight line
``arm/move_joints``         action ``skiros2_examples/MoveJoints``           the arm to a joint configuration
``arm/wrench``              ``geometry_msgs/WrenchStamped``                  the wrist force/torque (zeroed, filtered)
``arm/zero_wrench``         service ``std_srvs/Trigger``                     the current wrench becomes zero
``gripper/command``         action ``skiros2_examples/Gripper``              open/close; closing grasps an object
``robot_description``       parameter                                        the generated URDF
==========================  ===============================================  =======================================

Each action callback builds a motion, hands it to the simulation's thread (``WorkQueue``) and follows it: a
cancel (or a newer goal) stops it, the robot then holds where it is. Bad goals (unknown frame, values that are
not finite, unreachable poses, joint limits) abort with a message; the node goes on.
"""

import math

import actionlib
import rospy
from geometry_msgs.msg import WrenchStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger, TriggerResponse

from skiros2_examples.msg import (
    GripperAction,
    GripperFeedback,
    GripperResult,
    MoveArmAction,
    MoveArmFeedback,
    MoveArmResult,
    MoveJointsAction,
    MoveJointsFeedback,
    MoveJointsResult,
)

from ..core import motions
from ..core.arm_ik import CARRY, READY
from .conversions import in_map, planar, pose_stamped

__all__ = ["RobotDriver", "NAMED_CONFIGURATIONS"]

NAMED_CONFIGURATIONS = {"ready": READY, "carry": CARRY}
"""Arm configurations ``MoveJoints`` knows by name."""
GOAL_TIMEOUT = 10.0
"""Seconds a goal may wait for the simulation's thread to take it (it takes it at the next step)."""


class RobotDriver:
    """Serves one robot of the simulation.

    Args:
        name: the robot's name (namespace ``/<name>``, tf prefix ``<name>/``).
        queue: the simulation's ``WorkQueue``.
        stamp: a function returning the ``rospy.Time`` of the simulation's current time.
        hard_force_limit: the default force limit of arm motions (N).
    """

    def __init__(self, name, queue, stamp, hard_force_limit):
        self.name = name
        self.ns = "/" + name
        self.queue = queue
        self.stamp = stamp
        self.hard_force_limit = hard_force_limit
        self.joint_pub = rospy.Publisher(f"{self.ns}/joint_states", JointState, queue_size=5)
        self.wrench_pub = rospy.Publisher(f"{self.ns}/arm/wrench", WrenchStamped, queue_size=5)
        self._joint_msg = JointState()
        self._wrench_msg = WrenchStamped()
        self._wrench_msg.header.frame_id = f"{name}/panda_hand"
        self.servers = [
            actionlib.SimpleActionServer(f"{self.ns}/move_base", MoveBaseAction, self._move_base, auto_start=False),
            actionlib.SimpleActionServer(f"{self.ns}/arm/move_to", MoveArmAction, self._move_arm, auto_start=False),
            actionlib.SimpleActionServer(f"{self.ns}/arm/move_joints", MoveJointsAction, self._move_joints,
                                         auto_start=False),
            actionlib.SimpleActionServer(f"{self.ns}/gripper/command", GripperAction, self._gripper,
                                         auto_start=False),
        ]
        self.zero_srv = None

    def start(self, urdf):
        """Sets ``robot_description`` and starts the servers."""
        rospy.set_param(f"{self.ns}/robot_description", urdf)
        for server in self.servers:
            server.start()
        self.zero_srv = rospy.Service(f"{self.ns}/arm/zero_wrench", Trigger, self._zero_wrench)

    def shutdown(self):
        if self.zero_srv is not None:
            self.zero_srv.shutdown()
        for pub in (self.joint_pub, self.wrench_pub):
            pub.unregister()

    # --- publishing (the simulation's thread) --------------------------------------------------------
    def publish_joints(self, robot, stamp):
        msg = self._joint_msg
        msg.header.stamp = stamp
        msg.name, msg.position, msg.velocity, msg.effort = robot.joint_states()
        self.joint_pub.publish(msg)

    def publish_wrench(self, robot, stamp):
        msg = self._wrench_msg
        msg.header.stamp = stamp
        f = robot.wrench.filtered
        w = msg.wrench
        w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = f
        self.wrench_pub.publish(msg)

    # --- services -----------------------------------------------------------------------------------
    def _zero_wrench(self, _req):
        try:
            self.queue.submit(lambda sim: sim.robots[self.name].wrench.zero()).result(GOAL_TIMEOUT)
        except Exception as exc:  # the simulation stopped
            return TriggerResponse(False, f"cannot zero the wrench: {exc}")
        return TriggerResponse(True, f"{self.name}: wrist wrench zeroed")

    # --- actions ------------------------------------------------------------------------------------
    def _force_limit(self, requested):
        if requested and requested > 0.0 and math.isfinite(requested):
            return min(requested, self.hard_force_limit)
        return self.hard_force_limit

    def _follow(self, server, make, what, result_of, feedback_of):
        """Starts the motion ``make(sim, robot)`` on the simulation's thread and follows it to its end."""
        def start(sim):
            robot = sim.robots[self.name]
            return sim.start(self.name, make(sim, robot))

        try:
            motion = self.queue.submit(start).result(GOAL_TIMEOUT)
        except (ValueError, KeyError) as exc:
            rospy.logwarn(f"{self.ns} {what}: refused: {exc}")
            server.set_aborted(result_of(None, False, str(exc)), str(exc))
            return
        except Exception as exc:  # the simulation's thread is gone or stuck
            rospy.logerr(f"{self.ns} {what}: the simulation did not take the goal: {exc}")
            server.set_aborted(result_of(None, False, str(exc)), str(exc))
            return
        rospy.loginfo(f"{self.ns} {what}")
        last = None
        while not motion.wait(0.02):
            if server.is_preempt_requested() or rospy.is_shutdown():
                motion.cancel()
                motion.wait(2.0)
                rospy.loginfo(f"{self.ns} {what}: cancelled")
                server.set_preempted(result_of(motion, False, "cancelled"), "cancelled")
                return
            feedback = motion.feedback
            if feedback is not None and feedback is not last:
                last = feedback
                server.publish_feedback(feedback_of(feedback))
        if motion.status == motions.SUCCEEDED:
            rospy.loginfo(f"{self.ns} {what}: {motion.message}")
            server.set_succeeded(result_of(motion, True, motion.message), motion.message)
        elif motion.status == motions.CANCELLED and server.is_preempt_requested():
            server.set_preempted(result_of(motion, False, motion.message), motion.message)
        else:
            rospy.logwarn(f"{self.ns} {what}: {motion.status}: {motion.message}")
            server.set_aborted(result_of(motion, False, motion.message), motion.message)

    def _move_base(self, goal):
        server = self.servers[0]

        def make(sim, robot):
            x, y, yaw = planar(in_map(sim, goal.target_pose))
            return motions.BaseMotion(robot, (x, y, yaw))

        def result_of(_motion, _ok, _text):
            return MoveBaseResult()

        def feedback_of(feedback):
            (x, y, yaw), _ = feedback
            fb = MoveBaseFeedback()
            fb.base_position = pose_stamped(((x, y, 0.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))), "map",
                                            self.stamp())
            return fb

        p = goal.target_pose.pose.position
        self._follow(server, make, f"move_base to ({p.x:.3f}, {p.y:.3f}) in '{goal.target_pose.header.frame_id}'",
                     result_of, feedback_of)

    def _move_arm(self, goal):
        server = self.servers[1]
        speed = goal.speed if goal.speed > 0 and math.isfinite(goal.speed) else 0.1

        def make(sim, robot):
            return motions.ArmLineMotion(robot, in_map(sim, goal.target), speed=speed,
                                         hard_force_limit=self._force_limit(goal.max_force))

        def result_of(motion, ok, text):
            res = MoveArmResult(success=ok, message=text)
            if motion is not None and motion.result is not None:
                res.final_pose = pose_stamped(motion.result, "map", self.stamp())
                res.position_error = math.dist(motion.result[0], motion.target[0])
            return res

        def feedback_of(feedback):
            pose, distance, force = feedback
            return MoveArmFeedback(current_pose=pose_stamped(pose, "map", self.stamp()), distance_to_goal=distance,
                                   force=force)

        p = goal.target.pose.position
        self._follow(server, make, f"arm/move_to ({p.x:.3f}, {p.y:.3f}, {p.z:.3f}) in "
                                   f"'{goal.target.header.frame_id}' at {speed:.2f} m/s", result_of, feedback_of)

    def _move_joints(self, goal):
        server = self.servers[2]
        speed = goal.speed if goal.speed > 0 and math.isfinite(goal.speed) else 1.0
        named = goal.named_configuration.strip()

        def make(_sim, robot):
            if named:
                if named not in NAMED_CONFIGURATIONS:
                    raise ValueError(f"unknown configuration '{named}' (known: {', '.join(NAMED_CONFIGURATIONS)})")
                target = NAMED_CONFIGURATIONS[named]
            else:
                target = list(goal.positions)
                if not all(math.isfinite(v) for v in target):
                    raise ValueError(f"positions that are not finite: {target}")
            return motions.JointMotion(robot, target, speed=speed, hard_force_limit=self._force_limit(goal.max_force))

        def result_of(motion, ok, text):
            return MoveJointsResult(success=ok, message=text,
                                    positions=list(motion.result) if motion is not None and motion.result else [])

        def feedback_of(feedback):
            q, error = feedback
            return MoveJointsFeedback(positions=q, error=error)

        self._follow(server, make, f"arm/move_joints to {named or list(goal.positions)}", result_of, feedback_of)

    def _gripper(self, goal):
        server = self.servers[3]
        effort = goal.max_effort if goal.max_effort > 0 and math.isfinite(goal.max_effort) else 40.0

        def make(sim, robot):
            if not math.isfinite(goal.width):
                raise ValueError(f"width {goal.width} is not finite")
            return motions.GripperMotion(robot, sim.grasps, goal.width, effort)

        def result_of(motion, ok, text):
            res = GripperResult(success=ok, message=text)
            if motion is not None and motion.result is not None:
                res.width, res.effort, res.stalled, res.held_object = motion.result
                res.reached_goal = not res.stalled
            return res

        def feedback_of(feedback):
            return GripperFeedback(width=feedback[0])

        self._follow(server, make, f"gripper/command width {goal.width:.3f} m, {effort:.0f} N", result_of,
                     feedback_of)
