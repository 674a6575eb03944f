"""Skill descriptions of the task planner tests: a small pick-and-place world (drive, pick, place) with
relation, property and has-property conditions, a negative precondition, a numeric condition the planner
skips, and a Lock option (its hold condition contradicts its precondition)."""

from skiros2_common.core.abstract_skill import ParamOptions, SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element


class Drive(SkillDescription):
    """The robot drives from StartLocation to TargetLocation."""

    def createDescription(self):
        self.addParam("StartLocation", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("TargetLocation", Element("skiros:Location"), ParamTypes.Required)
        self.addPreCondition(self.getRelationCond("RobotAtStart", "skiros:at", "Robot", "StartLocation", True))
        self.addPreCondition(self.getRelationCond("NotAtTarget", "skiros:at", "Robot", "TargetLocation", False))
        self.addPostCondition(self.getRelationCond("NoLongerAtStart", "skiros:at", "Robot", "StartLocation", False))
        self.addPostCondition(self.getRelationCond("RobotAtTarget", "skiros:at", "Robot", "TargetLocation", True))


class Pick(SkillDescription):
    """The gripper of the robot's arm takes Object out of Container (where the robot is)."""

    def createDescription(self):
        self.addParam("Container", Element("skiros:Location"), ParamTypes.Inferred)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred, [ParamOptions.Lock])
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPreCondition(self.getRelationCond("ObjectInContainer", "skiros:contain", "Container", "Object", True))
        self.addPreCondition(self.getRelationCond("RobotAtContainer", "skiros:at", "Robot", "Container", True))
        self.addPreCondition(self.getPropCond("Light", "skiros:Weight", "Object", "<", 5.0, True))  # numeric: skipped
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", False))
        self.addPostCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))
        self.addPostCondition(self.getRelationCond("NotInContainer", "skiros:contain", "Container", "Object", False))


class Place(SkillDescription):
    """The gripper puts the Object it holds into PlacingLocation (where the robot is)."""

    def createDescription(self):
        self.addParam("PlacingLocation", Element("skiros:Location"), ParamTypes.Required)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.addPreCondition(self.getPropCond("NotEmpty", "skiros:ContainerState", "Gripper", "=", "Empty", False))
        self.addPreCondition(self.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))
        self.addPreCondition(self.getRelationCond("RobotAtTarget", "skiros:at", "Robot", "PlacingLocation", True))
        self.addPreCondition(self.getHasPropCond("Framed", "skiros:FrameId", "PlacingLocation", True))
        self.addPostCondition(self.getPropCond("EmptyHanded", "skiros:ContainerState", "Gripper", "=", "Empty", True))
        self.addPostCondition(self.getRelationCond("NotHolding", "skiros:contain", "Gripper", "Object", False))
        self.addPostCondition(self.getRelationCond("InPlace", "skiros:contain", "PlacingLocation", "Object", True))


class Wait(SkillDescription):
    """No world-state conditions: not an action of the domain."""

    def createDescription(self):
        self.addParam("Duration", 1.0, ParamTypes.Required)


class Inspect(SkillDescription):
    """Not available for planning."""

    def createDescription(self):
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addPreCondition(self.getRelationCond("RobotAtObject", "skiros:at", "Robot", "Object", True))
        self.addPostCondition(self.getHasPropCond("Inspected", "skiros:FrameId", "Object", True))
        self.setAvailableForPlanning(False)
