"""Primitives of the follow pose example: make poses, move them, make one pose follow another.

Every pose is a ``skiros:TransformationPose`` element of the world model with ``:Position`` and
``:OrientationEuler`` data (the spatial reasoner's data codes); the reasoner publishes each as a tf frame named
after its id, in the frame of ``skiros:Scene-0`` (``map``). A follower writes its pose back through its
parameter (the engine's auto-sync updates the element after the tick); a mover writes it with
``update_element_properties(pose, "AauSpatialReasoner")`` (only the pose properties).

==========================  ==============================  =====================================================
implementation              description                     what it does each tick
==========================  ==============================  =====================================================
``pose_generator``          ``PoseGenerator``               adds ``Pose`` at (x, y, z) under ``skiros:Scene-0``
                                                            unless it exists; succeeds at once
``pose_circle_mover``       ``PoseMover``                   turns ``Pose`` by 0.05 rad around axis ``Direction``
                                                            (0 x, 1 y, 2 z) through the origin; runs until
                                                            preempted
``pose_follower_one_axis``  ``PoseFollowerOneAxis``         ``Pose2`` a quarter closer to ``Pose`` on ``Axis``
``pose_follower_two_axis``  ``PoseFollowerTwoAxis``         the same on ``Axis1`` and ``Axis2``
``pose_follower_three_axis`` ``PoseFollowerThreeAxis``      the same on x, y and z
==========================  ==============================  =====================================================

A follower succeeds once the squared distance between the poses (on its axes, before its move) is below
``proximityThreshold`` (0.05 m^2).
"""

import math

from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import SkillDescription

__all__ = [
    "PoseFollowerOneAxis", "PoseFollowerThreeAxis", "PoseFollowerTwoAxis", "PoseGenerator", "PoseMover",
    "pose_circle_mover", "pose_follower_one_axis", "pose_follower_three_axis", "pose_follower_two_axis",
    "pose_generator",
]

SCENE = SCENE_ROOT


# ================================================================================================
# Descriptions
# ================================================================================================
class PoseGenerator(SkillDescription):
    """Adds ``Pose`` to the world model at (x, y, z), unless it is given (an element with an id)."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Optional)
        self.addParam("x", float, ParamTypes.Required)
        self.addParam("y", float, ParamTypes.Required)
        self.addParam("z", float, ParamTypes.Required)


class PoseMover(SkillDescription):
    """Moves ``Pose`` along or around axis ``Direction``."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Direction", 0, ParamTypes.Required, description="x: 0, y: 1, z: 2")


class PoseFollowerOneAxis(SkillDescription):
    """Moves ``Pose2`` towards ``Pose`` on ``Axis`` (0 x, 1 y, 2 z)."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Pose2", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Axis", float, ParamTypes.Required)


class PoseFollowerTwoAxis(SkillDescription):
    """Moves ``Pose2`` towards ``Pose`` on ``Axis1`` and ``Axis2``."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Pose2", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Axis1", float, ParamTypes.Required)
        self.addParam("Axis2", float, ParamTypes.Required)


class PoseFollowerThreeAxis(SkillDescription):
    """Moves ``Pose2`` towards ``Pose`` on all three axes."""

    def createDescription(self):
        # =======Params=========
        self.addParam("Pose", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("Pose2", Element("skiros:TransformationPose"), ParamTypes.Required)


# ================================================================================================
# Implementations
# ================================================================================================
class pose_generator(PrimitiveBase):
    """Creates a TransformationPose in the world model (under ``skiros:Scene-0``), if not already present."""

    def createDescription(self):
        self.setDescription(PoseGenerator(), self.__class__.__name__)

    def execute(self):
        pose = self.params["Pose"].value
        if pose.id:
            return self.success(f"{pose.id} exists")
        pose.setData(":Position", [self.params["x"].value, self.params["y"].value, self.params["z"].value])
        pose.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
        pose.addRelation(SCENE, "skiros:contain", "-1")
        self.wmi.add_element(pose)                  # writes the new id into the element (and so into the param)
        return self.success(f"Added {pose.id} at {pose.getData(':Position')}")


def _axis(value):
    """The axis index (0, 1, 2) a parameter value names, or None."""
    try:
        axis = int(value)
    except (TypeError, ValueError):
        axis = -1
    return axis if axis in (0, 1, 2) else None


class _Follower:
    """What the three followers share: ``Pose2`` a quarter of the way towards ``Pose`` on the given axes."""

    proximityThreshold = 0.05

    def follow(self, axes):
        pose = self.params["Pose"].value
        pose2 = self.params["Pose2"].value
        position = pose.getData(":Position")
        position2 = pose2.getData(":Position")
        if None in position or None in position2:
            return self.fail(f"{pose.id or 'Pose'} or {pose2.id or 'Pose2'} has no position", -1)
        self.dist = 0.0
        for i in axes:
            diff = position2[i] - position[i]
            self.dist += diff ** 2
            position2[i] -= diff / 4
        pose2.setData(":Position", position2)
        self.params["Pose2"].value = pose2          # written to the world model after the tick (auto-sync)
        if self.dist >= self.proximityThreshold:
            return self.step(f"Following pose: {pose2.id} at {_rounded(position2)} to {pose.id} at {_rounded(position)}")
        return None

    def onPreempt(self):
        return self.success("Done")


def _rounded(position):
    return [round(v, 3) for v in position]


class pose_follower_one_axis(_Follower, PrimitiveBase):
    """Makes ``Pose2`` follow ``Pose`` along one axis (``Axis``); succeeds when it is close."""

    def createDescription(self):
        self.setDescription(PoseFollowerOneAxis(), self.__class__.__name__)

    def execute(self):
        axis = _axis(self.params["Axis"].value)
        if axis is None:
            return self.fail(f"Axis must be 0, 1 or 2, got {self.params['Axis'].value}", -1)
        return self.follow([axis]) or self.success(f"Successful following along axis: {axis}")


class pose_follower_two_axis(_Follower, PrimitiveBase):
    """Makes ``Pose2`` follow ``Pose`` along two axes (``Axis1``, ``Axis2``); succeeds when it is close."""

    def createDescription(self):
        self.setDescription(PoseFollowerTwoAxis(), self.__class__.__name__)

    def execute(self):
        axes = [_axis(self.params["Axis1"].value), _axis(self.params["Axis2"].value)]
        if None in axes:
            return self.fail(f"Axis1 and Axis2 must be 0, 1 or 2, got {self.params['Axis1'].value} and "
                             f"{self.params['Axis2'].value}", -1)
        return self.follow(axes) or self.success(f"Successful following along axis: {axes}")


class pose_follower_three_axis(_Follower, PrimitiveBase):
    """Makes ``Pose2`` follow ``Pose`` on all axes; succeeds when it is close."""

    def createDescription(self):
        self.setDescription(PoseFollowerThreeAxis(), self.__class__.__name__)

    def execute(self):
        return self.follow([0, 1, 2]) or self.success("Successful following")


class pose_circle_mover(PrimitiveBase):
    """Turns ``Pose`` around axis ``Direction`` (through the origin) by ``angle`` rad per tick; runs until preempted.

    The orientation turns with it, so the frame keeps facing the same way relative to the circle's centre.
    """

    angle = 0.05

    def createDescription(self):
        self.setDescription(PoseMover(), self.__class__.__name__)

    def onPreempt(self):
        return self.success("Done")

    def execute(self):
        d = self.params["Direction"].value
        if d not in (0, 1, 2):
            return self.fail(f"wrong direction {d}: Direction must be 0 (x), 1 (y) or 2 (z)", -1)
        pose = self.params["Pose"].value
        p = pose.getData(":Position")
        o = pose.getData(":OrientationEuler")
        if None in p:
            return self.fail(f"{pose.id} has no position", -1)
        # the plane normal to the axis, turned by -angle as in the original ([[c, s], [-s, c]])
        a, b = [(1, 2), (0, 2), (0, 1)][d]
        c, s = math.cos(self.angle), math.sin(self.angle)
        p[a], p[b] = c * p[a] + s * p[b], -s * p[a] + c * p[b]
        o[d] = o[d] - self.angle
        pose.setData(":OrientationEuler", o)
        pose.setData(":Position", p)
        self.wmi.update_element_properties(pose, "AauSpatialReasoner")
        return self.step(f"turning: {_rounded(p)}")
