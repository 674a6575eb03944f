"""Grasp bookkeeping: which robot holds which object, and the fixed constraint that makes it follow the hand.

Friction alone lets a cube slip centimetres out of the Panda's fingers when the base drives; so, once the fingers
closed on an object that both touch, the object is fixed to ``panda_grasptarget`` where it is (a fixed
constraint with the current relative pose), and released when the gripper opens.
"""

from skiros2_common.core import geometry as geo

__all__ = ["Grasps"]

CONSTRAINT_FORCE = 500.0
"""Maximum force (N) of the grasp constraint."""


class Grasps:
    """The grasps of every robot in one simulation (simulation thread only).

    Args:
        p: the pybullet client.
        objects: {body id: name} of the objects that may be grasped.
    """

    def __init__(self, p, objects):
        self.p = p
        self.objects = dict(objects)
        self._held = {}   # robot name -> (object name, constraint id)

    def between_fingers(self, robot):
        """The graspable object both fingers of ``robot`` touch, or None."""
        touched = []
        for finger in robot.finger_joints:
            bodies = {c[2] for c in self.p.getContactPoints(bodyA=robot.body, linkIndexA=finger)}
            touched.append({b for b in bodies if b in self.objects})
        common = touched[0] & touched[1]
        return min(common) if common else None

    def attach(self, robot):
        """Fixes the object between the fingers to the tool link; returns its name ('' if there is none)."""
        if robot.name in self._held:
            return self._held[robot.name][0]
        body = self.between_fingers(robot)
        if body is None:
            return ""
        tool = robot.tool_pose()
        obj = self.p.getBasePositionAndOrientation(body)
        (rp, rq) = geo.relative(tool, (tuple(obj[0]), tuple(obj[1])))
        cid = self.p.createConstraint(robot.body, robot.tool_link, body, -1, self.p.JOINT_FIXED, (0, 0, 0),
                                      parentFramePosition=rp, childFramePosition=(0, 0, 0),
                                      parentFrameOrientation=rq, childFrameOrientation=(0, 0, 0, 1))
        self.p.changeConstraint(cid, maxForce=CONSTRAINT_FORCE)
        self._held[robot.name] = (self.objects[body], cid)
        return self.objects[body]

    def release(self, robot):
        """Removes the robot's grasp constraint; returns the name of the object it held ('' if none)."""
        held = self._held.pop(robot.name, None)
        if held is None:
            return ""
        self.p.removeConstraint(held[1])
        return held[0]

    def held(self, robot):
        """The name of the object ``robot`` holds ('' if none)."""
        held = self._held.get(robot.name)
        return held[0] if held else ""

    def holder_of(self, name):
        """The name of the robot holding the object ``name`` ('' if none)."""
        for robot, (obj, _) in self._held.items():
            if obj == name:
                return robot
        return ""

    def release_all(self):
        """Removes every grasp constraint (before a reset)."""
        for _, cid in self._held.values():
            self.p.removeConstraint(cid)
        self._held.clear()
