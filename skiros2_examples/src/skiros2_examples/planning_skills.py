"""The planning example's skill library: a mobile manipulator that locates, drives, picks and places.

The descriptions (CamelCase) say what a skill needs and does, in terms of the world model: its parameters and its
pre-, hold- and postconditions. The task manager turns every loaded skill whose description has preconditions and
postconditions into a planning action, so a goal such as ``(skiros:contain skiros:LargeBox-80 skiros:Starter-145)``
is planned as drive, pick, drive, place.

The implementations (snake_case) are *fakes*: they touch no hardware. Each is a compound skill (``SkillBase``) whose
``expand`` builds a small behaviour tree out of the standard library's primitives (``skiros2_std_skills``): a
``wait`` that stands for the motion, then world-model primitives that write the effect of the motion, with
``remap`` naming which of the parent's parameters a child parameter is bound to.

============  ==================================================================  =================================
description   parameters (plus the implicit inferred ``Robot``)                   implementation
============  ==================================================================  =================================
``Locate``    Container, Object (optional), Camera                                (none: description only)
``Drive``     StartLocation (inferred), TargetLocation                            ``drive_fake``
``Pick``      Container (inferred), Object, Arm, Gripper (inferred)               ``pick_fake``
``Place``     PlacingLocation, Arm, Gripper (inferred), Object (inferred)         ``place_fake``
============  ==================================================================  =================================

Load it with ``libraries_list:=[skiros2_examples, skiros2_std_skills]`` (the standard library provides ``wait``,
``wm_set_relation`` and ``wm_move_object``), see ``launch/planning_example.launch``.
"""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import SerialStar, SkillBase

__all__ = ["Drive", "Locate", "Pick", "Place", "drive_fake", "pick_fake", "place_fake"]

#: Seconds the fake skills wait, standing for the motion of the robot.
FAKE_MOTION_TIME = 1.0


# ================================================================================================
# Descriptions
# ================================================================================================
class Locate(SkillDescription):
    """Look into ``Container`` with ``Camera`` and find an ``Object`` of the kind the container is meant for.

    The abstract precondition ``ContainerForObject`` holds when the container's class or template references the
    object's kind (``skiros:partReference``), so that a goal may name a template (``skiros:starter``) instead of
    an element.
    """

    def createDescription(self):
        # =======Params=========
        self.addParam("Container", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Optional)
        self.addParam("Camera", Element("skiros:DepthCamera"), ParamTypes.Required)
        # =======PreConditions=========
        self.addPreCondition(self.getRelationCond("RobotAt", "skiros:at", "Robot", "Container", True))
        self.addPreCondition(self.getAbstractRelationCond("ContainerForObject", "skiros:partReference",
                                                          "Container", "Object", True))
        # =======PostConditions=========
        self.addPostCondition(self.getRelationCond("InContainer", "skiros:contain", "Container", "Object", True))
        self.addPostCondition(self.getHasPropCond("HasPosition", "skiros:PositionX", "Object", True))


class Drive(SkillDescription):
    """Drive the robot from where it is (``StartLocation``, inferred from ``skiros:at``) to ``TargetLocation``."""

    def createDescription(self):
        # =======Params=========
        self.addParam("StartLocation", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("TargetLocation", Element("skiros:Location"), ParamTypes.Required)
        # =======PreConditions=========
        self.addPreCondition(self.getRelationCond("RobotAt", "skiros:at", "Robot", "StartLocation", True))
        # =======PostConditions=========
        self.addPostCondition(self.getRelationCond("NotRobotAt", "skiros:at", "Robot", "StartLocation", False))
        self.addPostCondition(self.getRelationCond("RobotAt", "skiros:at", "Robot", "TargetLocation", True))


class Pick(SkillDescription):
    """Pick ``Object`` out of its ``Container`` (inferred) with the empty ``Gripper`` (inferred) of ``Arm``.

    The robot must stay at the container while it picks (hold condition).
    """

    def createDescription(self):
        # =======Params=========
        self.addParam("Container", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        # =======PreConditions=========
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPreCondition(self.getRelationCond("ObjectInContainer", "skiros:contain", "Container", "Object", True))
        # =======HoldConditions=========
        self.addHoldCondition(self.getRelationCond("RobotAtLocation", "skiros:at", "Robot", "Container", True))
        # =======PostConditions=========
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", False))
        self.addPostCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))


class Place(SkillDescription):
    """Place the ``Object`` held by the ``Gripper`` of ``Arm`` (both inferred) in ``PlacingLocation``.

    The robot must stay at the placing location while it places (hold condition).
    """

    def createDescription(self):
        # =======Params=========
        self.addParam("PlacingLocation", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Inferred)
        # =======PreConditions=========
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))
        # =======HoldConditions=========
        self.addHoldCondition(self.getRelationCond("RobotAtLocation", "skiros:at", "Robot", "PlacingLocation", True))
        # =======PostConditions=========
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPostCondition(self.getRelationCond("NotHolding", "skiros:contain", "Gripper", "Object", False))
        self.addPostCondition(self.getRelationCond("InPlace", "skiros:contain", "PlacingLocation", "Object", True))


# ================================================================================================
# Fake implementations
# ================================================================================================
def _fake_motion(skill):
    """The child standing for the motion of a fake skill: wait ``FAKE_MOTION_TIME`` seconds."""
    return skill.skill("Wait", "wait", specify={"Duration": FAKE_MOTION_TIME})


class drive_fake(SkillBase):
    """Drive: wait, then move the robot's ``skiros:at`` relation from StartLocation to TargetLocation.

    The robot cannot be remapped onto ``Src`` of ``wm_set_relation`` (every skill has its own ``Robot``
    parameter), so the subtree is built at every start (``_expand_on_start``), when ``self.params["Robot"]``
    holds the robot of the task, and the robot is specified as ``Src``.
    """

    def createDescription(self):
        self.setDescription(Drive(), self.__class__.__name__)
        self._expand_on_start = True

    def expand(self, skill):
        robot = self.params["Robot"].value
        skill.setProcessor(SerialStar())
        skill(
            _fake_motion(self),
            self.skill("WmSetRelation", "wm_set_relation", remap={"Dst": "StartLocation"},
                       specify={"Src": robot, "Relation": "skiros:at", "RelationState": False}),
            self.skill("WmSetRelation", "wm_set_relation", remap={"Dst": "TargetLocation"},
                       specify={"Src": robot, "Relation": "skiros:at", "RelationState": True}),
        )


class pick_fake(SkillBase):
    """Pick: wait, then move Object from its Container into the Gripper (which becomes Full, the container Empty)."""

    def createDescription(self):
        self.setDescription(Pick(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            _fake_motion(self),
            self.skill("WmMoveObject", "wm_move_object",
                       remap={"StartLocation": "Container", "TargetLocation": "Gripper"}),
        )


class place_fake(SkillBase):
    """Place: wait, then move Object from the Gripper (which becomes Empty) into PlacingLocation."""

    def createDescription(self):
        self.setDescription(Place(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            _fake_motion(self),
            self.skill("WmMoveObject", "wm_move_object",
                       remap={"StartLocation": "Gripper", "TargetLocation": "PlacingLocation"}),
        )
