"""Where things are, from the world model: poses in map through the chain of frames, approach poses, grasp poses.

A frame in the world model is the ``skiros:FrameId`` of an element (its id) whose pose is given in its
``skiros:BaseFrameId``; ``map`` is the root. Skills compute their motion goals from these poses (no tf lookup,
so that a tick never waits), in map, which the simulator's drivers take.
"""

import math

from skiros2_common.core import geometry as geo
from skiros2_common.core.vocabulary import BASE_FRAME_ID, CONTAIN, FRAME_ID, HAS_A, LINKED_TO_FRAME_ID
from skiros2_common.core.world_element import SELF

__all__ = ["DOWN", "GeometryError", "approach_pose", "element_pose", "frame_of", "pose_in_map", "spatial_parent",
           "tool_down_pose", "tool_yaw"]

DOWN = (1.0, 0.0, 0.0, 0.0)
"""The tool pointing down (its z axis along map's -z)."""
SPATIAL = (CONTAIN, HAS_A)
_MAX_DEPTH = 16


class GeometryError(ValueError):
    """A pose cannot be computed from the world model; the message says which element lacks what."""


def _first(element, key):
    if not element.hasProperty(key, not_none=True):
        return None
    return element.getProperty(key).value


def element_pose(element):
    """The pose of an element in its ``skiros:BaseFrameId``: ``((x, y, z), (qx, qy, qz, qw))``.

    Raises:
        GeometryError: the element has no position.
    """
    pose = geo.element_pose(element)
    if pose is None:
        raise GeometryError(f"{element.id} ({element.label}) has no position in the world model")
    return pose


def frame_of(element):
    """The tf frame of an element: its ``skiros:LinkedToFrameId`` if it follows one, else its FrameId (id)."""
    return _first(element, LINKED_TO_FRAME_ID) or _first(element, FRAME_ID) or element.id


def pose_in_map(wmi, element):
    """The pose of ``element`` in map, composing the poses along its BaseFrameIds.

    Raises:
        GeometryError: a pose is missing, or the chain ends in a frame that is not map (e.g. a robot link:
            elements held by a gripper are not static and have no pose here).
    """
    pose = element_pose(element)
    current = element
    for _ in range(_MAX_DEPTH):
        base = _first(current, BASE_FRAME_ID) or "map"
        if base in ("map", "world"):
            return pose
        if not wmi.is_scene_element(base):
            raise GeometryError(f"{element.id} ({element.label}) is in the frame '{base}', not in a world-model "
                                "frame chain to map")
        current = wmi.get_element(base)
        pose = geo.compose(element_pose(current), pose)
    raise GeometryError(f"the frame chain of {element.id} is longer than {_MAX_DEPTH}")


def spatial_parent(wmi, element):
    """The element that contains (or has) ``element``, or None."""
    for r in element.getRelations(pred=list(SPATIAL), obj=SELF):
        if wmi.is_scene_element(r["src"]):
            return wmi.get_element(r["src"])
    return None


def approach_pose(wmi, location):
    """Where a robot parks to work at ``location``: the location itself if it is an ``skiros:ApproachPose``,
    else the approach pose contained in it or in the nearest of its spatial parents (a tray's workstation).

    Returns:
        (x, y, yaw) in map.

    Raises:
        GeometryError: none of them has an approach pose.
    """
    current = location
    for _ in range(_MAX_DEPTH):
        if current is None:
            break
        if current.type == "skiros:ApproachPose":
            (x, y, _), q = pose_in_map(wmi, current)
            return x, y, geo.euler_from_quaternion(q)[2]
        for r in current.getRelations(subj=SELF, pred=CONTAIN):
            child = wmi.get_element(r["dst"])
            if child.type == "skiros:ApproachPose":
                (x, y, _), q = pose_in_map(wmi, child)
                return x, y, geo.euler_from_quaternion(q)[2]
        current = spatial_parent(wmi, current)
    raise GeometryError(f"no skiros:ApproachPose at {location.id} ({location.label}) or at what contains it: "
                        "add one to the scene (where a robot parks to reach it)")


def tool_down_pose(target_pose, height, current_yaw):
    """The tool pose above ``target_pose`` (in map), pointing down, turned like the target.

    The yaw is the target's plus a multiple of 90 degrees (cubes and trays look the same every quarter turn),
    the one closest to ``current_yaw``, so that the wrist turns as little as it can.
    """
    (x, y, z), q = target_pose
    yaw = geo.euler_from_quaternion(q)[2]
    turns = round((current_yaw - yaw) / (math.pi / 2))
    yaw += turns * math.pi / 2
    return (x, y, z + height), geo.q_multiply(geo.quaternion_from_euler(0.0, 0.0, yaw), DOWN)


def tool_yaw(orientation):
    """The yaw of a tool pointing down (the rotation about map's z that ``tool_down_pose`` applied)."""
    q = geo.q_multiply(orientation, geo.q_conjugate(DOWN))
    return geo.euler_from_quaternion(q)[2]

