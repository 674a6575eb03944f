"""Pick and place of parts by a robot standing at the containers (``skiros:at``), with fake implementations.

============  ===================================================================  ==============================
description   parameters (plus the implicit ``Robot``)                               implementation
============  ===================================================================  ==============================
``PickPart``  Container (Required), Part, Arm (Inferred), Gripper (Inferred)          ``pick_part``
``PlacePart`` Target, Part (Inferred), Arm (Inferred), Gripper (Inferred)             ``place_part``
============  ===================================================================  ==============================

Both require the robot at the container (``skiros:at``) and its own arm and gripper (``hasA``), so a plan gives each
step to a robot that stands there. Each implementation waits ``MOTION_TIME`` seconds (the "motion") and then moves
the part in the world model (``wm_move_object``). ``pick_part`` fails once, after its motion and without touching
the world model, for every part whose label starts with ``slippery`` ("the part slipped"): the task planner's
re-planning picks it again. The Container of a pick is Required (not Inferred), so a part moved away after the
planning fails the pick's precondition at its start instead of being grounded elsewhere.
"""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import SerialStar, SkillBase

MOTION_TIME = 1.0


class PickPart(SkillDescription):
    """Pick ``Part`` out of ``Container`` with the robot's empty gripper; the robot stands at the container."""

    def createDescription(self):
        self.addParam("Container", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Part", Element("skiros:Product"), ParamTypes.Required)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getRelationCond("RobotAtContainer", "skiros:at", "Robot", "Container", True))
        self.addPreCondition(self.getRelationCond("PartInContainer", "skiros:contain", "Container", "Part", True))
        self.addPreCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", False))
        self.addPostCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Part", True))
        self.addPostCondition(self.getRelationCond("NotInContainer", "skiros:contain", "Container", "Part", False))


class PlacePart(SkillDescription):
    """Place the ``Part`` the robot's gripper holds into ``Target``; the robot stands at the target."""

    def createDescription(self):
        self.addParam("Target", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Part", Element("skiros:Product"), ParamTypes.Inferred)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getRelationCond("RobotAtTarget", "skiros:at", "Robot", "Target", True))
        self.addPreCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Part", True))
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPostCondition(self.getRelationCond("NotHolding", "skiros:contain", "Gripper", "Part", False))
        self.addPostCondition(self.getRelationCond("InTarget", "skiros:contain", "Target", "Part", True))


class SlipOnce(SkillDescription):
    """Fails once per part whose label starts with ``slippery`` (the part slipped out of the gripper)."""

    def createDescription(self):
        self.addParam("Part", Element("skiros:Product"), ParamTypes.Required)


class slip_once(PrimitiveBase):
    slipped = set()  # ids of the parts that slipped already (one skill manager process)

    def createDescription(self):
        self.setDescription(SlipOnce(), self.__class__.__name__)

    def execute(self):
        part = self.params["Part"].value
        if part.label.startswith("slippery") and part.id not in slip_once.slipped:
            slip_once.slipped.add(part.id)
            return self.fail(f"{part.id} slipped out of the gripper", -1)
        return self.success("held")


def _motion(skill):
    return skill.skill("Wait", "wait", specify={"Duration": MOTION_TIME})


class pick_part(SkillBase):
    """Wait, check the grip (``slip_once``), move the part from the container into the gripper."""

    def createDescription(self):
        self.setDescription(PickPart(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            _motion(self),
            self.skill("SlipOnce", "slip_once"),
            self.skill("WmMoveObject", "wm_move_object",
                       remap={"StartLocation": "Container", "TargetLocation": "Gripper", "Object": "Part"}),
        )


class place_part(SkillBase):
    """Wait, move the part from the gripper into the target."""

    def createDescription(self):
        self.setDescription(PlacePart(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            _motion(self),
            self.skill("WmMoveObject", "wm_move_object",
                       remap={"StartLocation": "Gripper", "TargetLocation": "Target", "Object": "Part"}),
        )
