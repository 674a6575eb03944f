"""One mobile Panda in the simulation: its joints and links, the commands the controllers send it, its state and
its wrist force/torque sensor.

The base's three virtual joints and the arm joints are position controlled with forces far above what the arm's
reactions can move, so the base stays where it is commanded while the arm works; the fingers are position
controlled with the effort the gripper command allows.
"""

import math

from skiros2_common.core import geometry as geo

from .arm_ik import CARRY
from .robot_urdf import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, RobotFrames

__all__ = ["MobilePanda", "WrenchSensor"]

BASE_FORCE = 20000.0
"""Force (N, N m) of the base's virtual joints: far above the arm's reactions."""
ARM_FORCES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
"""The Panda's joint torque limits (N m)."""
FINGER_MAX_WIDTH = 0.08
"""The gripper's widest opening (m); each finger moves half of it."""


class WrenchSensor:
    """The force/torque sensor of the hand joint: zeroable, low-pass filtered.

    Args:
        smoothing: weight of the newest reading in the exponential filter (1: no filter).
    """

    def __init__(self, smoothing=0.25):
        self.smoothing = smoothing
        self.offset = (0.0,) * 6
        self.filtered = (0.0,) * 6
        self.raw = (0.0,) * 6
        self._zero_requested = True

    def update(self, reading):
        """Feeds one raw reading (fx, fy, fz, tx, ty, tz); a pending zeroing takes it as the new offset."""
        self.raw = tuple(reading)
        if self._zero_requested:
            self.offset = self.raw
            self.filtered = (0.0,) * 6
            self._zero_requested = False
            return
        a = self.smoothing
        self.filtered = tuple((1 - a) * f + a * (r - o) for f, r, o in zip(self.filtered, self.raw, self.offset,
                                                                            strict=True))

    def zero(self):
        """The next reading becomes the zero."""
        self._zero_requested = True

    @property
    def force(self):
        """The filtered force's magnitude (N)."""
        return math.sqrt(sum(c * c for c in self.filtered[:3]))


class MobilePanda:
    """A mobile Panda body in a pybullet client.

    Args:
        p: the pybullet client (``pybullet_utils.bullet_client.BulletClient``).
        body: the body id of the loaded URDF (``robot_urdf.mobile_panda_urdf``).
        name: the robot's name; ``prefix`` = ``name + "/"``.
        ik: an ``ArmIk``.
    """

    def __init__(self, p, body, name, ik):
        self.p, self.body, self.name, self.ik = p, body, name, ik
        self.prefix = name + "/"
        self.frames = RobotFrames(self.prefix)
        joints = {}
        links = {"map": -1}
        for j in range(p.getNumJoints(body)):
            info = p.getJointInfo(body, j)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        self.links = links
        self.base_joints = [joints[self.prefix + n] for n in BASE_JOINTS]
        self.arm_joints = [joints[self.prefix + n] for n in ARM_JOINTS]
        self.finger_joints = [joints[self.prefix + n] for n in FINGER_JOINTS]
        self.movable = self.base_joints + self.arm_joints + self.finger_joints
        self.joint_names = [p.getJointInfo(body, j)[1].decode() for j in self.movable]
        self.tool_link = links[self.frames.tool]
        self.hand_link = links[self.frames.hand]
        self.arm_base_link = links[self.frames.arm_base]
        self.sensor_joint = joints[self.prefix + "panda_hand_joint"]
        p.enableJointForceTorqueSensor(body, self.sensor_joint, True)
        self.wrench = WrenchSensor()
        for j in self.finger_joints:
            p.changeDynamics(body, j, lateralFriction=0.6, spinningFriction=0.01)
        self.base_target = [0.0, 0.0, 0.0]
        self.arm_target = list(CARRY)
        self.finger_target = FINGER_MAX_WIDTH / 2
        self.finger_force = 20.0

    # --- commands -----------------------------------------------------------------------------------
    def place(self, x, y, yaw, arm=CARRY, finger=FINGER_MAX_WIDTH / 2):
        """Puts the robot at a base pose and arm configuration at once (start, reset), holding it there."""
        for j, v in zip(self.base_joints, (x, y, yaw), strict=True):
            self.p.resetJointState(self.body, j, v)
        for j, v in zip(self.arm_joints, arm, strict=True):
            self.p.resetJointState(self.body, j, v)
        for j in self.finger_joints:
            self.p.resetJointState(self.body, j, finger)
        self.base_target, self.arm_target, self.finger_target = [x, y, yaw], list(arm), finger
        self.wrench.zero()

    def hold_here(self):
        """Commands the measured positions (the robot stops where it is)."""
        q = self.positions()
        self.base_target = q[:3]
        self.arm_target = q[3:10]

    def hold_arm_here(self):
        """Commands the measured arm positions (the arm stops where it is; the base keeps its target)."""
        self.arm_target = self.arm_positions()

    def targets(self):
        """The commanded positions (base, arm, finger) and the finger force, to restore them later."""
        return list(self.base_target), list(self.arm_target), self.finger_target, self.finger_force

    def set_targets(self, targets):
        """Commands what ``targets()`` returned."""
        base, arm, self.finger_target, self.finger_force = targets
        self.base_target, self.arm_target = list(base), list(arm)

    def apply(self):
        """Sends the commanded positions to the joint motors (every step)."""
        p = self.p
        p.setJointMotorControlArray(self.body, self.base_joints, p.POSITION_CONTROL, targetPositions=self.base_target,
                                    forces=[BASE_FORCE] * 3, positionGains=[0.3] * 3)
        p.setJointMotorControlArray(self.body, self.arm_joints, p.POSITION_CONTROL, targetPositions=self.arm_target,
                                    forces=ARM_FORCES, positionGains=[0.3] * 7)
        p.setJointMotorControlArray(self.body, self.finger_joints, p.POSITION_CONTROL,
                                    targetPositions=[self.finger_target] * 2, forces=[self.finger_force] * 2,
                                    positionGains=[0.1] * 2)

    # --- state --------------------------------------------------------------------------------------
    def joint_states(self):
        """(names, positions, velocities, efforts) of the movable joints: base, arm, fingers."""
        states = self.p.getJointStates(self.body, self.movable)
        return (self.joint_names, [s[0] for s in states], [s[1] for s in states], [s[3] for s in states])

    def positions(self):
        """Measured positions: base x, y, yaw, the seven arm joints, the two fingers."""
        return [s[0] for s in self.p.getJointStates(self.body, self.movable)]

    def arm_positions(self):
        return [s[0] for s in self.p.getJointStates(self.body, self.arm_joints)]

    def base_pose(self):
        """Measured (x, y, yaw) of the base in map."""
        return [s[0] for s in self.p.getJointStates(self.body, self.base_joints)]

    def finger_width(self):
        """The measured opening of the gripper (m)."""
        return sum(s[0] for s in self.p.getJointStates(self.body, self.finger_joints))

    def link_pose(self, link):
        """The pose of a link (index, or name with the prefix) in map."""
        index = self.links[link] if isinstance(link, str) else link
        if index == -1:
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
        state = self.p.getLinkState(self.body, index, computeForwardKinematics=True)
        return tuple(state[4]), tuple(state[5])

    def tool_pose(self):
        """The pose of ``panda_grasptarget`` in map."""
        return self.link_pose(self.tool_link)

    def arm_base_pose(self):
        """The pose of ``panda_link0`` in map."""
        return self.link_pose(self.arm_base_link)

    def to_arm_base(self, pose):
        """A pose in map expressed in ``panda_link0`` (as the IK wants it)."""
        return geo.relative(self.arm_base_pose(), pose)

    def read_sensor(self):
        """Reads the wrist sensor into ``wrench`` (every step)."""
        self.wrench.update(self.p.getJointState(self.body, self.sensor_joint)[2])
