"""The primitives of the simulated mobile Panda: one ROS action of its drivers each (``PrimitiveActionClient``),
a force monitor, and ``locate`` (an object's pose as the camera sees it).

Goals are computed from the world model when the skill starts (``world_geometry``), in map; the drivers are the
devices' ``skiros:DriverAddress``. None of these is meant for the planner (``setAvailableForPlanning(False)``):
the compound skills ``drive``, ``pick`` and ``place`` (``compounds``) are.

=================  ===============================================================  ===========================
description        parameters (plus the implicit ``Robot``)                          driver
=================  ===============================================================  ===========================
``BaseMoveTo``     Target (a location: its approach pose)                            ``<robot>`` move_base
``ArmMoveAbove``   Arm, Gripper (inferred), Target, Height, Speed                    ``<arm>/move_to``
``ArmRetreat``     Arm, Gripper (inferred), Distance, Speed                          ``<arm>/move_to``
``ArmMoveJoints``  Arm, Configuration ("carry", "ready"), Speed                      ``<arm>/move_joints``
``GripperOpen``    Gripper, Width                                                    ``<gripper>``
``GripperClose``   Gripper, Object (that must end in the hand), Effort               ``<gripper>``
``ZeroWrench``     Arm                                                               ``<arm>/zero_wrench``
``MonitorForce``   Arm (its ``skiros:Force`` follows the wrist wrench every tick)    ``<arm>/wrench``
``Locate``         Container, Object (optional), Camera (inferred: the robot's)      tf (camera, object)
=================  ===============================================================  ===========================
"""

import math
import time

from actionlib_msgs.msg import GoalStatus

from skiros2_common.core import geometry as geo
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element
from skiros2_examples.planning_skills import Locate
from skiros2_std_skills.action_client_primitive import PrimitiveActionClient, goal_status_name
from skiros2_world_model.core.world_model_abstract_interface import WmException

from . import drivers
from .world_geometry import approach_pose, frame_of, pose_in_map, tool_down_pose, tool_yaw

__all__ = ["ArmMoveAbove", "ArmMoveJoints", "ArmRetreat", "BaseMoveTo", "GripperClose", "GripperOpen",
           "MonitorForce", "ZeroWrench", "arm_move_above", "arm_move_joints", "arm_retreat", "base_move_to",
           "gripper_close", "gripper_open", "locate", "monitor_force", "zero_wrench", "FORCE_PROPERTY",
           "CAMERA_RANGE", "CAMERA_HALF_ANGLE"]

FORCE_PROPERTY = "skiros:Force"
"""The arm's property that ``monitor_force`` keeps at the wrist force (N)."""
CAMERA_RANGE = 2.0
"""Metres: objects farther from the camera are not seen."""
CAMERA_HALF_ANGLE = math.radians(50.0)
"""Objects more than this off the camera's axis are not seen."""
_STEP_ERROR = -1


def _prop(element, key, default=None):
    if element is None or not element.hasProperty(key, not_none=True):
        return default
    return element.getProperty(key).value


def _pose_msg(pose, frame="map"):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = frame
    (msg.pose.position.x, msg.pose.position.y, msg.pose.position.z), q = pose
    msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = q
    return msg


def _tool_pose(gripper):
    """The tool's pose in map from tf (None when tf does not have it yet)."""
    import rospy

    try:
        t = drivers.tf_buffer().lookup_transform("map", frame_of(gripper), rospy.Time(0)).transform
    except Exception:  # tf2 lookup errors: not there (yet)
        return None
    return (t.translation.x, t.translation.y, t.translation.z), (t.rotation.x, t.rotation.y, t.rotation.z,
                                                                  t.rotation.w)


class _DriverAction(PrimitiveActionClient):
    """An action of a driver: the goal is made in ``onStart`` by ``make_goal`` (a clear failure when it cannot be),
    the action's result turns into success or failure, with the driver's message."""

    server_timeout = 5.0  # the first start connects; later starts find the client connected
    action_type = None

    def action_name(self):
        return self._action

    def make_goal(self):
        """Override: return the goal (raise ValueError, GeometryError or WmException when there is none)."""
        raise NotImplementedError

    def buildClient(self):
        return drivers.action_client(self._action, self.action_type)

    def buildGoal(self):
        return self._goal

    def onInit(self):
        self._action = ""
        return super().onInit()

    def onStart(self):
        try:
            self._action = self.driver()
            self._goal = self.make_goal()
        except (ValueError, WmException) as exc:
            return self.startError(str(exc), _STEP_ERROR)
        return super().onStart()

    def onFeedback(self, msg):
        return self.step(self.describe_feedback(msg))

    def describe_feedback(self, _msg):
        return ""

    def onDone(self, status, result):
        text = self.client.get_goal_status_text()
        if status == GoalStatus.SUCCEEDED:
            return self.success(text)
        return self.fail(f"{self._action}: {goal_status_name(status)}: {text}", _STEP_ERROR)


# ================================================================================================
# Base
# ================================================================================================
class BaseMoveTo(SkillDescription):
    """Drive the robot's base to where it parks to work at ``Target`` (its approach pose)."""

    def createDescription(self):
        self.addParam("Target", Element("skiros:Location"), ParamTypes.Required)
        self.setAvailableForPlanning(False)


class base_move_to(_DriverAction):
    """``move_base`` of the robot (its ``skiros:DriverAddress``) to the approach pose of Target."""

    def createDescription(self):
        self.setDescription(BaseMoveTo(), self.__class__.__name__)

    @property
    def action_type(self):
        from move_base_msgs.msg import MoveBaseAction

        return MoveBaseAction

    def driver(self):
        return drivers.driver_address(self.params["Robot"].value)

    def make_goal(self):
        from move_base_msgs.msg import MoveBaseGoal

        x, y, yaw = approach_pose(self._wmi, self.params["Target"].value)
        self._where = (x, y, yaw)
        return MoveBaseGoal(target_pose=_pose_msg(((x, y, 0.0), geo.quaternion_from_euler(0.0, 0.0, yaw))))

    def describe_feedback(self, msg):
        p = msg.base_position.pose.position
        x, y, _ = self._where
        return f"at ({p.x:.2f}, {p.y:.2f}), {math.hypot(x - p.x, y - p.y):.2f} m to go"


# ================================================================================================
# Arm
# ================================================================================================
class _ArmDescription(SkillDescription):
    def arm_and_gripper(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("ArmHasGripper", "skiros:hasA", "Arm", "Gripper", True))
        self.setAvailableForPlanning(False)


class ArmMoveAbove(_ArmDescription):
    """Move the tool, pointing down, along a line to ``Height`` metres above ``Target``'s frame, turned like it."""

    def createDescription(self):
        self.arm_and_gripper()
        self.addParam("Target", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Height", 0.1, ParamTypes.Required, description="metres above the target's frame")
        self.addParam("Speed", 0.1, ParamTypes.Required, description="mean speed, m/s")


class _arm_action(_DriverAction):
    """An arm motion. When the driver stops it for contact (its hard force limit), the arm holds where it stopped
    and the skill goes on running for ``CONTACT_GRACE`` seconds, so that the hold condition of the skill that
    watches the force (``place``: the arm's ``skiros:Force``, kept by ``monitor_force``) is what ends it, with
    its own code; a skill without such a condition then fails with the driver's message."""

    CONTACT_GRACE = 0.5

    def onStart(self):
        self._contact = None
        return super().onStart()

    def onDone(self, status, result):
        text = self.client.get_goal_status_text()
        if status == GoalStatus.ABORTED and text.startswith("contact force"):
            self._contact = (time.monotonic(), text)
            return self.step(f"stopped by contact: {text}")
        return super().onDone(status, result)

    def execute(self):
        if self._contact is not None:
            since, text = self._contact
            if time.monotonic() - since > self.CONTACT_GRACE:
                return self.fail(f"{self._action}: {text}", _STEP_ERROR)
            return self.step(f"stopped by contact: {text}")
        return super().execute()

    @property
    def action_type(self):
        from skiros2_examples.msg import MoveArmAction

        return MoveArmAction

    def driver(self):
        return drivers.driver_address(self.params["Arm"].value) + "/move_to"

    def describe_feedback(self, msg):
        return f"{msg.distance_to_goal * 100:.1f} cm to go, {msg.force:.1f} N"


class arm_move_above(_arm_action):
    """The arm's ``move_to`` to the tool pose above Target (Target's pose in map from the world model)."""

    def createDescription(self):
        self.setDescription(ArmMoveAbove(), self.__class__.__name__)

    def make_goal(self):
        from skiros2_examples.msg import MoveArmGoal

        target = self.params["Target"].value
        tool = _tool_pose(self.params["Gripper"].value)
        current_yaw = tool_yaw(tool[1]) if tool else 0.0
        pose = tool_down_pose(pose_in_map(self._wmi, target), self.params["Height"].value, current_yaw)
        return MoveArmGoal(target=_pose_msg(pose), speed=self.params["Speed"].value)


class ArmRetreat(_ArmDescription):
    """Move the tool ``Distance`` metres back along its axis (up, when it points down)."""

    def createDescription(self):
        self.arm_and_gripper()
        self.addParam("Distance", 0.1, ParamTypes.Required, description="metres")
        self.addParam("Speed", 0.1, ParamTypes.Required, description="mean speed, m/s")


class arm_retreat(_arm_action):
    """The arm's ``move_to`` to a pose given in the tool's own frame (the gripper's LinkedToFrameId)."""

    def createDescription(self):
        self.setDescription(ArmRetreat(), self.__class__.__name__)

    def make_goal(self):
        from skiros2_examples.msg import MoveArmGoal

        pose = ((0.0, 0.0, -self.params["Distance"].value), (0.0, 0.0, 0.0, 1.0))
        return MoveArmGoal(target=_pose_msg(pose, frame_of(self.params["Gripper"].value)),
                           speed=self.params["Speed"].value)


class ArmMoveJoints(SkillDescription):
    """Move the arm to a named joint configuration ("carry": folded for driving, "ready")."""

    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Configuration", "carry", ParamTypes.Required)
        self.addParam("Speed", 1.0, ParamTypes.Required, description="rad/s")
        self.setAvailableForPlanning(False)


class arm_move_joints(_DriverAction):
    """The arm's ``move_joints`` to Configuration."""

    def createDescription(self):
        self.setDescription(ArmMoveJoints(), self.__class__.__name__)

    @property
    def action_type(self):
        from skiros2_examples.msg import MoveJointsAction

        return MoveJointsAction

    def driver(self):
        return drivers.driver_address(self.params["Arm"].value) + "/move_joints"

    def make_goal(self):
        from skiros2_examples.msg import MoveJointsGoal

        return MoveJointsGoal(named_configuration=self.params["Configuration"].value,
                              speed=self.params["Speed"].value)

    def describe_feedback(self, msg):
        return f"{msg.error:.2f} rad to go"


# ================================================================================================
# Gripper
# ================================================================================================
class GripperOpen(SkillDescription):
    """Open the gripper to ``Width`` metres (releasing what it holds)."""

    def createDescription(self):
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Required)
        self.addParam("Width", 0.08, ParamTypes.Required, description="metres between the fingers")
        self.setAvailableForPlanning(False)


class _gripper_action(_DriverAction):
    @property
    def action_type(self):
        from skiros2_examples.msg import GripperAction

        return GripperAction

    def driver(self):
        return drivers.driver_address(self.params["Gripper"].value)


class gripper_open(_gripper_action):
    """The gripper's command to Width."""

    def createDescription(self):
        self.setDescription(GripperOpen(), self.__class__.__name__)

    def make_goal(self):
        from skiros2_examples.msg import GripperGoal

        return GripperGoal(width=self.params["Width"].value, max_effort=40.0)


class GripperClose(SkillDescription):
    """Close the gripper on ``Object``; fails unless the gripper then holds it."""

    def createDescription(self):
        self.addParam("Gripper", Element("rparts:GripperEffector"), ParamTypes.Required)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addParam("Effort", 40.0, ParamTypes.Required, description="N per finger")
        self.setAvailableForPlanning(False)


class gripper_close(_gripper_action):
    """The gripper's command to width 0; the result must name the object's PerceptionFrameId."""

    def createDescription(self):
        self.setDescription(GripperClose(), self.__class__.__name__)

    def make_goal(self):
        from skiros2_examples.msg import GripperGoal

        obj = self.params["Object"].value
        self._expected = _prop(obj, "skiros:PerceptionFrameId")
        if not self._expected:
            raise ValueError(f"{obj.id} ({obj.label}) has no skiros:PerceptionFrameId: the gripper cannot tell "
                             "whether it holds it")
        return GripperGoal(width=0.0, max_effort=self.params["Effort"].value)

    def onDone(self, status, result):
        if status == GoalStatus.SUCCEEDED and result is not None and result.held_object != self._expected:
            held = result.held_object or "nothing"
            return self.fail(f"closed on {held}, not on {self._expected} ({result.width * 1000:.0f} mm)",
                             _STEP_ERROR)
        return super().onDone(status, result)


# ================================================================================================
# Force
# ================================================================================================
class ZeroWrench(SkillDescription):
    """Zero the wrist force/torque sensor of ``Arm`` (the current wrench becomes zero, the arm's Force 0)."""

    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.setAvailableForPlanning(False)


def zero_arm_wrench(arm):
    """Calls the arm's ``zero_wrench`` service and sets the arm element's Force to 0 (not written to the world
    model: the caller's parameter carries it). Raises ValueError when the driver does not answer."""
    from std_srvs.srv import Trigger

    name = drivers.driver_address(arm) + "/zero_wrench"
    try:
        answer = drivers.service(name, Trigger)()
    except Exception as exc:  # rospy.ServiceException, ROSException: no such service now
        raise ValueError(f"{name} did not answer: {exc}") from exc
    if not answer.success:
        raise ValueError(f"{name}: {answer.message}")
    arm.setProperty(FORCE_PROPERTY, 0.0)


class zero_wrench(PrimitiveBase):
    """Calls ``<arm>/zero_wrench`` when it starts (a few milliseconds), then succeeds."""

    def createDescription(self):
        self.setDescription(ZeroWrench(), self.__class__.__name__)

    def onStart(self):
        arm = self.params["Arm"].value
        try:
            zero_arm_wrench(arm)
        except ValueError as exc:
            return self.startError(str(exc), _STEP_ERROR)
        self.params["Arm"].value = arm      # written back to the world model after the tick
        return True

    def execute(self):
        return self.success("wrench zeroed")


class MonitorForce(SkillDescription):
    """Keep ``Arm``'s ``skiros:Force`` at the wrist force (N), every tick, until preempted."""

    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.setAvailableForPlanning(False)


class monitor_force(PrimitiveBase):
    """Reads the latest ``<arm>/wrench`` each tick and writes its force into the arm element when it changed by
    0.2 N or more (the engine writes changed parameters to the world model after the tick). Never ends by itself:
    run it in parallel with the motion it watches; hold conditions on ``skiros:Force`` then act on it."""

    WRITE_STEP = 0.2

    def createDescription(self):
        self.setDescription(MonitorForce(), self.__class__.__name__)

    def onStart(self):
        from geometry_msgs.msg import WrenchStamped

        try:
            self._wrench = drivers.latest(drivers.driver_address(self.params["Arm"].value) + "/wrench", WrenchStamped)
        except ValueError as exc:
            return self.startError(str(exc), _STEP_ERROR)
        self._written = _prop(self.params["Arm"].value, FORCE_PROPERTY)
        return True

    def execute(self):
        msg = self._wrench.msg
        if msg is None:
            return self.step("waiting for the wrist wrench")
        f = msg.wrench.force
        force = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
        if self._written is None or abs(force - self._written) >= self.WRITE_STEP:
            arm = self.params["Arm"].value
            arm.setProperty(FORCE_PROPERTY, force)
            self.params["Arm"].value = arm
            self._written = force
        return self.step(f"{force:.1f} N")

    def onPreempt(self):
        return self.success("stopped watching the force")


# ================================================================================================
# Perception
# ================================================================================================
class locate(PrimitiveBase):
    """Locate (``planning_skills.Locate``): the pose of Object in Container as the robot's camera sees it.

    The simulator publishes every object as a tf frame (the object's ``skiros:PerceptionFrameId``); the object is
    seen when it is within ``CAMERA_RANGE`` of the camera and ``CAMERA_HALF_ANGLE`` of its axis, and it is
    in the container's footprint. Its pose is written in the Container's frame. Without Object, the objects the
    world model has in Container are located, and Object becomes the first. Not for the planner: its
    postcondition "Container contains Object" would let plans skip picking and placing.
    """

    WAIT = 2.0  # seconds locate waits for tf to have the frames

    def createDescription(self):
        self.setDescription(Locate(), self.__class__.__name__)
        self.setAvailableForPlanning(False)

    def modifyDescription(self, skill):
        skill.addPreCondition(skill.getRelationCond("RobotHasCamera", "skiros:hasA", "Robot", "Camera", True))

    def onStart(self):
        self._since = None
        container = self.params["Container"].value
        obj = self.params["Object"].value if self.params["Object"].values else None
        if obj is not None and obj.id:
            self._targets = [obj]
        else:
            self._targets = [self._wmi.get_element(r["dst"]) for r in container.getRelations(subj="-1",
                                                                                            pred="skiros:contain")]
            self._targets = [t for t in self._targets if _prop(t, "skiros:PerceptionFrameId")]
            if not self._targets:
                return self.startError(f"the world model has no object in {container.id} ({container.label})",
                                       _STEP_ERROR)
        drivers.tf_buffer()
        return True

    def execute(self):
        import rospy

        now = rospy.get_time()
        if self._since is None:
            self._since = now
        buffer = drivers.tf_buffer()
        container = self.params["Container"].value
        camera = frame_of(self.params["Camera"].value)
        seen = []
        for obj in self._targets:
            name = _prop(obj, "skiros:PerceptionFrameId")
            if not name:
                return self.fail(f"{obj.id} ({obj.label}) has no skiros:PerceptionFrameId", _STEP_ERROR)
            try:
                in_camera = buffer.lookup_transform(camera, name, rospy.Time(0)).transform.translation
                in_container = buffer.lookup_transform(frame_of(container), name, rospy.Time(0)).transform
            except Exception as exc:  # tf2 lookup errors: the frames are not (yet) on tf
                if now - self._since < self.WAIT:
                    return self.step(f"waiting for tf ({name})")
                return self.fail(f"cannot see {name}: {exc}", _STEP_ERROR)
            distance = math.sqrt(in_camera.x ** 2 + in_camera.y ** 2 + in_camera.z ** 2)
            angle = math.acos(max(-1.0, min(1.0, in_camera.x / distance))) if distance > 0 else 0.0
            if distance > CAMERA_RANGE or angle > CAMERA_HALF_ANGLE:
                return self.fail(f"{obj.label} is not in the camera's view ({distance:.2f} m away, "
                                 f"{math.degrees(angle):.0f} degrees off its axis)", _STEP_ERROR)
            t, r = in_container.translation, in_container.rotation
            size = [_prop(container, f"skiros:Size{a}", 0.0) for a in "XYZ"]
            outside = any(abs(v) > s / 2 + 0.01 for v, s in zip((t.x, t.y), size[:2], strict=True) if s)
            if outside or (size[2] and not -0.01 < t.z < size[2] + 0.02):
                return self.fail(f"{obj.label} is not in {container.label} (at {t.x:.2f}, {t.y:.2f}, {t.z:.2f} in "
                                 "its frame)", _STEP_ERROR)
            if not obj.hasRelation(container.id, "skiros:contain", "-1"):
                return self.fail(f"the world model does not have {obj.label} in {container.label}", _STEP_ERROR)
            obj.setData(":Position", [t.x, t.y, t.z])
            obj.setData(":Orientation", [r.x, r.y, r.z, r.w])
            obj.setProperty("skiros:BaseFrameId", container.id)
            seen.append(obj)
        self.params["Object"].setValues(seen)
        return self.success("located " + ", ".join(f"{o.label} at ({o.getData(':Position')[0]:.3f}, "
                                                   f"{o.getData(':Position')[1]:.3f}) in {container.label}"
                                                   for o in seen))
