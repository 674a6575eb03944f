"""Inverse kinematics of the Panda arm, solved on a fixed-base copy of the arm in a pybullet client of its own.

Solving on the mobile robot itself would let pybullet move the virtual base joints too (IK then misses by
centimetres once they are held in place); the copy has only the arm, so the solution is exact for the arm.
Targets are poses of ``panda_grasptarget`` in ``panda_link0``.
"""

import math
import os

from skiros2_common.core import geometry as geo

__all__ = ["ArmIk", "CARRY", "READY"]

READY = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
"""The Panda's usual ready configuration (the hand down in front of the arm)."""
CARRY = (0.0, -1.2, 0.0, -2.7, 0.0, 1.5, 0.785)
"""Arm folded over the platform, the hand down: the configuration for driving."""

_TOOL_LINK = 11          # panda_grasptarget in panda.urdf
_ARM = tuple(range(7))   # panda_joint1..7
_FINGERS = (9, 10)


class ArmIk:
    """IK of one Panda arm. Not thread-safe: use it from the simulation's thread.

    Args:
        data_path: pybullet_data's folder.
        bullet_client_module: ``pybullet_utils.bullet_client`` (passed in so this module imports no pybullet).
        pybullet: the pybullet module.
    """

    def __init__(self, data_path, bullet_client_module, pybullet):
        self._pb = pybullet
        self._p = bullet_client_module.BulletClient(connection_mode=pybullet.DIRECT)
        self._body = self._p.loadURDF(os.path.join(data_path, "franka_panda", "panda.urdf"), useFixedBase=True)
        infos = [self._p.getJointInfo(self._body, j) for j in range(self._p.getNumJoints(self._body))]
        movable = [i for i in infos if i[2] != pybullet.JOINT_FIXED]
        self.lower = [i[8] for i in movable]
        self.upper = [i[9] for i in movable]
        self.ranges = [u - lo for lo, u in zip(self.lower, self.upper, strict=True)]
        self._rest = list(READY) + [0.02, 0.02]

    def close(self):
        """Disconnects the client."""
        try:
            self._p.disconnect()
        except Exception:  # already gone
            pass

    def _set(self, q):
        for j, v in zip(_ARM, q, strict=True):
            self._p.resetJointState(self._body, j, v)

    def forward(self, q):
        """The tool pose in ``panda_link0`` for arm joints ``q``: ``((x, y, z), (qx, qy, qz, qw))``."""
        self._set(q)
        state = self._p.getLinkState(self._body, _TOOL_LINK, computeForwardKinematics=True)
        return tuple(state[4]), tuple(state[5])

    def solve(self, seed, pose, iterations=8):
        """Joint positions reaching ``pose`` (tool in ``panda_link0``), starting from ``seed``.

        Returns:
            (q, position_error, angle_error): the seven joint positions (within limits) and how far their tool
            pose is from ``pose`` (metres, radians).
        """
        position, orientation = pose
        q = list(seed)
        best = (q, math.inf, math.inf)
        for k in range(iterations):
            self._set(q)
            if k == 0:  # null space towards the ready pose first (elbow up), then exact refinement from there
                solution = self._p.calculateInverseKinematics(
                    self._body, _TOOL_LINK, position, orientation, lowerLimits=self.lower, upperLimits=self.upper,
                    jointRanges=self.ranges, restPoses=self._rest, maxNumIterations=60, residualThreshold=1e-6)
            else:
                solution = self._p.calculateInverseKinematics(self._body, _TOOL_LINK, position, orientation,
                                                              maxNumIterations=60, residualThreshold=1e-6)
            q = [min(max(v, lo), hi) for v, lo, hi in zip(solution[:7], self.lower, self.upper, strict=False)]
            reached = self.forward(q)
            dp = math.dist(reached[0], position)
            da = geo.q_angle(geo.q_multiply(geo.q_conjugate(reached[1]), orientation))
            if dp + 0.1 * da < best[1] + 0.1 * best[2]:
                best = (q, dp, da)
            if dp < 1e-4 and da < 1e-3:
                break
        return best
