"""Conversions between ROS messages and the simulator core's poses ``((x, y, z), (qx, qy, qz, qw))``."""

import math

from geometry_msgs.msg import PoseStamped, TransformStamped

from skiros2_common.core import geometry as geo

__all__ = ["MAP_FRAMES", "in_map", "planar", "pose_from_msg", "pose_stamped", "resolve_frame", "transform_stamped",
           "yaw_of"]

MAP_FRAMES = ("", "map", "world")
"""Frame names that mean the simulation's world frame (``world`` is ``map``: skiros.launch publishes identity)."""


def pose_from_msg(msg):
    """A ``geometry_msgs/Pose`` as a pose tuple.

    Raises:
        ValueError: a value is not finite, or the quaternion has no length.
    """
    p, q = msg.position, msg.orientation
    values = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
    if not geo.is_finite(values):
        raise ValueError(f"the pose has values that are not finite: {values}")
    return (p.x, p.y, p.z), geo.q_normalize((q.x, q.y, q.z, q.w))


def _fill_pose(msg, pose):
    (msg.position.x, msg.position.y, msg.position.z), q = pose
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
    return msg


def pose_stamped(pose, frame, stamp):
    """A pose tuple as a ``geometry_msgs/PoseStamped``."""
    msg = PoseStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp
    _fill_pose(msg.pose, pose)
    return msg


def transform_stamped(pose, parent, child, stamp):
    """A pose tuple (of ``child`` in ``parent``) as a ``geometry_msgs/TransformStamped``."""
    msg = TransformStamped()
    msg.header.frame_id, msg.header.stamp, msg.child_frame_id = parent, stamp, child
    (t, q) = pose
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = t
    msg.transform.rotation.x, msg.transform.rotation.y, msg.transform.rotation.z, msg.transform.rotation.w = q
    return msg


def yaw_of(orientation):
    """The rotation about z of a quaternion (rad)."""
    return geo.euler_from_quaternion(orientation)[2]


def resolve_frame(sim, frame):
    """The pose in map of a frame the simulation knows: map/world, a robot link, a named thing.

    Raises:
        ValueError: the frame is unknown (the message says which frames are known).
    """
    if frame in MAP_FRAMES:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
    for robot in sim.robots.values():
        if frame in robot.links:
            return robot.link_pose(frame)
    if sim.world.find(frame) is not None:
        return sim.pose(frame)
    robots = ", ".join(f"{r.prefix}<link>" for r in sim.robots.values())
    raise ValueError(f"unknown frame '{frame}': use map (or world), a robot link ({robots}) or a thing of the "
                     f"world ({', '.join(sorted(sim.bodies))})")


def in_map(sim, msg):
    """A ``geometry_msgs/PoseStamped`` as a pose tuple in map (see ``resolve_frame``)."""
    pose = pose_from_msg(msg.pose)
    return geo.compose(resolve_frame(sim, msg.header.frame_id.lstrip("/")), pose)


def planar(pose):
    """(x, y, yaw) of a pose tuple."""
    (x, y, _), q = pose
    yaw = yaw_of(q)
    if not math.isfinite(yaw):
        raise ValueError("the orientation has no yaw")
    return x, y, yaw

