"""The skills the task manager plans with, for the simulated mobile Panda: ``drive``, ``pick`` and ``place``
implement the planning example's descriptions (``planning_skills``: the paper's Listing 1), so that a goal such as
``(skiros:contain skiros:Tray-7 skiros:Cube-4)`` is planned as drive, pick, drive, place and runs on the
simulator. ``put_down_safely`` and ``place_or_recover`` are the reactions of use case B.

=====================  ========================================================================================
implementation         subtree
=====================  ========================================================================================
``drive``              arm to "carry", base to the target's approach pose, then ``Robot at`` moves
                       (``wm_set_relation``)
``pick``               locate the object, open, above it, down to it, close on it, ``wm_move_object`` into the
                       gripper, back up, "carry"
``place``              zero the wrist sensor (at start); in parallel with ``monitor_force``: above the
                       location, down (slowly), open, ``wm_move_object`` into the location, back up, locate it
                       there, "carry". Hold conditions: the robot at the location, the arm's contact force
                       below ``FORCE_LIMIT``
``put_down_safely``    back up, "carry", drive to a safe tray, place there
``place_or_recover``   place; if that fails (e.g. the force hold condition), ``put_down_safely``
=====================  ========================================================================================
"""

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_examples.planning_skills import Drive, Pick, Place
from skiros2_skill.core.skill import ParallelFs, SelectorStar, SerialStar, SkillBase
from skiros2_world_model.core.world_model_abstract_interface import WmException

from .primitives import FORCE_PROPERTY, zero_arm_wrench

__all__ = ["FORCE_LIMIT", "PLACE_CLEARANCE", "PlaceOrRecover", "PutDownSafely", "drive", "pick", "place",
           "place_or_recover", "put_down_safely"]

FORCE_LIMIT = 15.0
"""N: ``place`` holds while the arm's sensed contact force stays below it (the simulator's hard limit is 60 N)."""
PLACE_CLEARANCE = 0.015
"""Metres between a placed object's bottom and its container's frame when the gripper opens (the floor is 6 mm)."""
APPROACH_HEIGHT = 0.10
"""Metres above the grasp or place pose where the tool arrives first."""
GRASP_SPEED, APPROACH_SPEED, RETREAT_SPEED = 0.05, 0.25, 0.12


def _robot_has(skill, key, element_type, label):
    """Adds an inferred device parameter ``key`` of the robot (``Robot hasA key``) to the node ``skill``."""
    if not skill.params.hasParam(key):
        skill.addParam(key, Element(element_type), ParamTypes.Inferred)
    skill.addPreCondition(skill.getRelationCond(label, "skiros:hasA", "Robot", key, True))


class drive(SkillBase):
    """Drive: the arm folded ("carry"), then the base to TargetLocation's approach pose, then the robot's
    ``skiros:at`` moves from StartLocation to TargetLocation. The robot is specified on the relation children at
    every start (``_expand_on_start``), as in the planning example's ``drive_fake``."""

    def createDescription(self):
        self.setDescription(Drive(), self.__class__.__name__)
        self._expand_on_start = True

    def modifyDescription(self, skill):
        _robot_has(skill, "Arm", "rparts:ArmDevice", "RobotHasArm")

    def expand(self, skill):
        robot = self.params["Robot"].value
        skill.setProcessor(SerialStar())
        skill(
            self.skill("ArmMoveJoints", "arm_move_joints", specify={"Configuration": "carry"}),
            self.skill("BaseMoveTo", "base_move_to", remap={"Target": "TargetLocation"}),
            self.skill("WmSetRelation", "wm_set_relation", remap={"Dst": "StartLocation"},
                       specify={"Src": robot, "Relation": "skiros:at", "RelationState": False}),
            self.skill("WmSetRelation", "wm_set_relation", remap={"Dst": "TargetLocation"},
                       specify={"Src": robot, "Relation": "skiros:at", "RelationState": True}),
        )


class pick(SkillBase):
    """Pick (Listing 1): locate Object in Container, grasp it from above, move it into the Gripper in the world
    model, lift it and fold the arm."""

    def createDescription(self):
        self.setDescription(Pick(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill("Locate", "locate"),
            self.skill("GripperOpen", "gripper_open"),
            self.skill("ArmMoveAbove", "arm_move_above", remap={"Target": "Object"},
                       specify={"Height": APPROACH_HEIGHT, "Speed": APPROACH_SPEED}),
            self.skill("ArmMoveAbove", "arm_move_above", remap={"Target": "Object"},
                       specify={"Height": 0.0, "Speed": GRASP_SPEED}),
            self.skill("GripperClose", "gripper_close"),
            self.skill("WmMoveObject", "wm_move_object", remap={"StartLocation": "Container",
                                                                 "TargetLocation": "Gripper"}),
            self.skill("ArmRetreat", "arm_retreat", specify={"Distance": 0.15, "Speed": RETREAT_SPEED}),
            self.skill("ArmMoveJoints", "arm_move_joints", specify={"Configuration": "carry"}),
        )


class place(SkillBase):
    """Place (the planning example's description) with the contact force watched: it holds while the arm's
    ``skiros:Force`` (kept by ``monitor_force``, running in parallel) is below ``FORCE_LIMIT``. The wrist sensor
    is zeroed when it starts (the held object's weight is then part of the zero)."""

    def createDescription(self):
        self.setDescription(Place(), self.__class__.__name__)
        self._expand_on_start = True

    def modifyDescription(self, skill):
        skill.addHoldCondition(skill.getPropCond("ContactForceBelowLimit", FORCE_PROPERTY, "Arm", "<", FORCE_LIMIT,
                                                 True))

    def onStart(self):
        arm = self.params["Arm"].value
        try:
            zero_arm_wrench(arm)            # arm is the node's own element: its hold check sees Force 0
            self.wmi.update_element_properties(arm)
        except (ValueError, WmException) as exc:
            return self.startError(f"cannot zero the wrist sensor: {exc}", -1)
        return True

    def expand(self, skill):
        obj = self.params["Object"].value
        size = obj.getProperty("skiros:SizeZ").value if obj.hasProperty("skiros:SizeZ", not_none=True) else 0.05
        height = size / 2 + PLACE_CLEARANCE
        skill.setProcessor(ParallelFs())
        skill(
            self.skill("MonitorForce", "monitor_force"),
            self.skill(SerialStar())(
                self.skill("ArmMoveAbove", "arm_move_above", remap={"Target": "PlacingLocation"},
                           specify={"Height": height + APPROACH_HEIGHT, "Speed": APPROACH_SPEED}),
                self.skill("ArmMoveAbove", "arm_move_above", remap={"Target": "PlacingLocation"},
                           specify={"Height": height, "Speed": GRASP_SPEED}),
                self.skill("GripperOpen", "gripper_open"),
                self.skill("WmMoveObject", "wm_move_object", remap={"StartLocation": "Gripper",
                                                                     "TargetLocation": "PlacingLocation"}),
                self.skill("ArmRetreat", "arm_retreat", specify={"Distance": APPROACH_HEIGHT, "Speed": RETREAT_SPEED}),
                self.skill("Locate", "locate", remap={"Container": "PlacingLocation"}),
                self.skill("ArmMoveJoints", "arm_move_joints", specify={"Configuration": "carry"}),
            ),
        )


def _holding(description, arm_type):
    """The parameters and preconditions of a skill for what the robot's gripper holds: Arm (``arm_type``),
    Gripper and Object inferred, with "the arm has the gripper" and "the gripper holds the object"."""
    description.addParam("Arm", Element("rparts:ArmDevice"), arm_type)
    description.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
    description.addParam("Object", Element("skiros:Product"), ParamTypes.Inferred)
    description.addPreCondition(description.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
    description.addPreCondition(description.getRelationCond("Holding", "skiros:contain", "Gripper", "Object", True))
    description.setAvailableForPlanning(False)


class PutDownSafely(SkillDescription):
    """Put what the gripper holds into a safe tray (when the robot was stopped, or placing failed)."""

    def createDescription(self):
        self.addParam("SafeLocation", Element("skiros:SafeTray"), ParamTypes.Inferred)
        _holding(self, ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))
        self.addPostCondition(self.getRelationCond("InSafeLocation", "skiros:contain", "SafeLocation", "Object", True))


class put_down_safely(SkillBase):
    """Back up, fold the arm, drive to the safe tray and place the object there."""

    def createDescription(self):
        self.setDescription(PutDownSafely(), self.__class__.__name__)

    def onStart(self):
        log.info("put_down_safely", f"putting {self.params['Object'].value.label} down in "
                                    f"{self.params['SafeLocation'].value.label}")
        return True

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill("ArmRetreat", "arm_retreat", specify={"Distance": 0.06, "Speed": RETREAT_SPEED}),
            self.skill("ArmMoveJoints", "arm_move_joints", specify={"Configuration": "carry"}),
            self.skill("Drive", "drive", remap={"TargetLocation": "SafeLocation"}),
            self.skill("Place", "place", remap={"PlacingLocation": "SafeLocation"}),
        )


class PlaceOrRecover(SkillDescription):
    """Place the held Object in PlacingLocation; when placing fails, put it down in a safe tray instead."""

    def createDescription(self):
        self.addParam("PlacingLocation", Element("skiros:Location"), ParamTypes.Required)
        _holding(self, ParamTypes.Required)


class place_or_recover(SkillBase):
    """SelectorStar: ``place`` in PlacingLocation, else ``put_down_safely`` (the recovery branch)."""

    def createDescription(self):
        self.setDescription(PlaceOrRecover(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SelectorStar())
        skill(
            self.skill("Place", "place"),
            self.skill("PutDownSafely", "put_down_safely"),
        )
