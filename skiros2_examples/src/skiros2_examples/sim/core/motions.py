"""Motions: what the controllers do, step by step, for one command (drive the base, move the arm along a line or
in joint space, open or close the gripper).

A motion is created by the thread that receives a command and then advanced only by the simulation's thread
(``start`` once, ``step`` every simulation step). Other threads read ``status``, ``message``, ``feedback`` and
``result`` (each an immutable value replaced as a whole) and may call ``cancel``. A motion ends ``succeeded``,
``aborted`` (with a message: unreachable, blocked, contact force above the hard limit) or ``cancelled``; the robot
then holds where it is.
"""

import math
import threading

from skiros2_common.core import geometry as geo

from .robot import FINGER_MAX_WIDTH

__all__ = ["ABORTED", "ACTIVE", "CANCELLED", "PENDING", "SUCCEEDED", "ArmLineMotion", "BaseMotion", "GripperMotion",
           "JointMotion", "Motion", "smooth"]

PENDING, ACTIVE, SUCCEEDED, ABORTED, CANCELLED = "pending", "active", "succeeded", "aborted", "cancelled"
_DONE = (SUCCEEDED, ABORTED, CANCELLED)


def smooth(tau):
    """Cubic ease in/out of ``tau`` in [0, 1] (zero speed at both ends; peak speed 1.5 times the mean)."""
    tau = min(max(tau, 0.0), 1.0)
    return tau * tau * (3.0 - 2.0 * tau)


def _wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def _slerp(a, b, s):
    dot = sum(x * y for x, y in zip(a, b, strict=True))
    if dot < 0.0:
        b, dot = tuple(-c for c in b), -dot
    if dot > 0.9995:
        return geo.q_normalize(tuple(x + s * (y - x) for x, y in zip(a, b, strict=True)))
    theta = math.acos(dot)
    wa, wb = math.sin((1 - s) * theta) / math.sin(theta), math.sin(s * theta) / math.sin(theta)
    return tuple(wa * x + wb * y for x, y in zip(a, b, strict=True))


class Motion:
    """Base class: the status protocol and the hard force limit.

    Args:
        robot: the ``MobilePanda`` it moves.
        hard_force_limit: N; an arm motion whose wrist force passes it stops and aborts (None: not checked).
    """

    channel = ""

    def __init__(self, robot, hard_force_limit=None):
        self.robot = robot
        self.hard_force_limit = hard_force_limit
        self.status = PENDING
        self.message = ""
        self.feedback = None
        self.result = None
        self.elapsed = 0.0
        self._cancel = False
        self._done = threading.Event()

    # --- any thread ---------------------------------------------------------------------------------
    @property
    def done(self):
        return self.status in _DONE

    def cancel(self):
        """Asks the motion to stop at the next step (the robot holds where it is)."""
        self._cancel = True

    def wait(self, timeout=None):
        """Waits until the motion ended; True if it did."""
        return self._done.wait(timeout)

    # --- the simulation's thread --------------------------------------------------------------------
    def advance(self, dt):
        """One simulation step of this motion."""
        if self.done:
            return
        if self.status == PENDING:
            self.status = ACTIVE
            if self._start() is False:
                return
        if self._cancel:
            self.robot.hold_here()
            self.finish(CANCELLED, "cancelled")
            return
        if self.hard_force_limit is not None and self.robot.wrench.force > self.hard_force_limit:
            self.robot.hold_here()
            self.finish(ABORTED, f"contact force {self.robot.wrench.force:.1f} N above the hard limit "
                                 f"{self.hard_force_limit:.1f} N: stopped")
            return
        self.elapsed += dt
        self._step(dt)

    def finish(self, status, message=""):
        """Ends the motion (simulation thread)."""
        try:
            self.result = self._result()
        except Exception as exc:  # a result that cannot be read must not keep the motion from ending
            message = f"{message} (no result: {type(exc).__name__}: {exc})"
        self.message = message
        self.status = status
        self._done.set()

    def abort(self, message):
        """Ends the motion as aborted without moving (simulation thread)."""
        self.finish(ABORTED, message)
        return False

    def _start(self):
        """Override: set up; return False after ``abort`` when the command cannot be done."""
        return True

    def _step(self, dt):
        raise NotImplementedError

    def _result(self):
        return None


class BaseMotion(Motion):
    """Drives the base to (x, y, yaw) in map along a straight line, turning on the way.

    Args:
        target: (x, y, yaw).
        speed, turn_speed: mean speeds (m/s, rad/s) of the eased profile.
        tolerance: (m, rad) the measured pose must reach.
    """

    channel = "base"

    def __init__(self, robot, target, speed=0.5, turn_speed=1.0, tolerance=(0.01, 0.02)):
        super().__init__(robot)
        self.target = tuple(float(v) for v in target)
        self.speed, self.turn_speed, self.tolerance = speed, turn_speed, tolerance

    def _start(self):
        self.origin = self.robot.base_pose()
        x0, y0, a0 = self.origin
        x1, y1, a1 = self.target
        self.turn = _wrap(a1 - a0)
        self.distance = math.hypot(x1 - x0, y1 - y0)
        self.duration = max(self.distance / self.speed, abs(self.turn) / self.turn_speed, 0.05)
        return True

    def _step(self, dt):
        s = smooth(self.elapsed / self.duration)
        (x0, y0, a0), (x1, y1, _) = self.origin, self.target
        self.robot.base_target = [x0 + s * (x1 - x0), y0 + s * (y1 - y0), a0 + s * self.turn]
        x, y, a = self.robot.base_pose()
        position_error = math.hypot(x1 - x, y1 - y)
        angle_error = abs(_wrap(self.target[2] - a))
        self.feedback = ((x, y, a), position_error)
        if self.elapsed >= self.duration:
            if position_error <= self.tolerance[0] and angle_error <= self.tolerance[1]:
                self.finish(SUCCEEDED, f"reached ({x1:.3f}, {y1:.3f}, {self.target[2]:.3f}) within "
                                       f"{position_error * 1000:.1f} mm")
            elif self.elapsed > self.duration + 3.0:
                self.robot.hold_here()
                self.finish(ABORTED, f"blocked: {position_error:.3f} m and {angle_error:.3f} rad from the goal "
                                     f"{self.duration + 3.0:.1f} s after start")

    def _result(self):
        return tuple(self.robot.base_pose())


class JointMotion(Motion):
    """Moves the arm joints to ``target`` (seven positions, within the limits) at a mean ``speed`` (rad/s)."""

    channel = "arm"

    def __init__(self, robot, target, speed=1.0, hard_force_limit=None, tolerance=0.01):
        super().__init__(robot, hard_force_limit)
        self.target = [float(v) for v in target]
        self.speed, self.tolerance = speed, tolerance

    def _start(self):
        if len(self.target) != 7:
            return self.abort(f"expected 7 arm joint positions, got {len(self.target)}")
        for i, (v, lo, hi) in enumerate(zip(self.target, self.robot.ik.lower, self.robot.ik.upper, strict=False)):
            if not lo <= v <= hi:
                return self.abort(f"panda_joint{i + 1} = {v:.3f} is outside its limits [{lo:.3f}, {hi:.3f}]")
        self.origin = self.robot.arm_positions()
        span = max(abs(b - a) for a, b in zip(self.origin, self.target, strict=True))
        self.duration = max(span / self.speed, 0.05)
        return True

    def _step(self, dt):
        s = smooth(self.elapsed / self.duration)
        self.robot.arm_target = [a + s * (b - a) for a, b in zip(self.origin, self.target, strict=True)]
        q = self.robot.arm_positions()
        error = max(abs(a - b) for a, b in zip(q, self.target, strict=True))
        self.feedback = (q, error)
        if self.elapsed >= self.duration:
            if error <= self.tolerance:
                self.finish(SUCCEEDED, f"reached the configuration within {error:.4f} rad")
            elif self.elapsed > self.duration + 2.0:
                self.robot.hold_here()
                self.finish(ABORTED, f"blocked: {error:.3f} rad from the configuration")

    def _result(self):
        return self.robot.arm_positions()


class ArmLineMotion(Motion):
    """Moves the tool (``panda_grasptarget``) along a straight line to a pose in map.

    The pose is checked for reachability first (IK on the arm alone; an unreachable pose aborts without
    moving). Along the way the IK is solved at ``ik_rate`` Hz of simulated time for the next point of the eased
    line, and the joint targets are interpolated between those solutions at every step.

    Args:
        target: ((x, y, z), (qx, qy, qz, qw)) in map.
        speed: mean linear speed (m/s); turn_speed: mean angular speed (rad/s).
        tolerance: (m, rad) the measured tool pose must reach.
    """

    channel = "arm"

    def __init__(self, robot, target, speed=0.1, turn_speed=0.8, hard_force_limit=None, tolerance=(0.005, 0.03),
                 ik_rate=25.0, reach_tolerance=(0.005, 0.02)):
        super().__init__(robot, hard_force_limit)
        self.target = (tuple(target[0]), geo.q_normalize(target[1]))
        self.speed, self.turn_speed, self.tolerance = speed, turn_speed, tolerance
        self.ik_period = 1.0 / ik_rate
        self.reach_tolerance = reach_tolerance

    def _start(self):
        robot = self.robot
        self.goal_local = robot.to_arm_base(self.target)
        q_goal, dp, da = robot.ik.solve(robot.arm_positions(), self.goal_local)
        if dp > self.reach_tolerance[0] or da > self.reach_tolerance[1]:
            (x, y, z), _ = self.target
            return self.abort(f"unreachable pose ({x:.3f}, {y:.3f}, {z:.3f}) in map: the closest the arm gets is "
                              f"{dp * 1000:.0f} mm and {da:.2f} rad away")
        self.start_local = robot.to_arm_base(robot.tool_pose())
        distance = math.dist(self.start_local[0], self.goal_local[0])
        angle = geo.q_angle(geo.q_multiply(geo.q_conjugate(self.start_local[1]), self.goal_local[1]))
        self.duration = max(distance / self.speed, angle / self.turn_speed, 0.05)
        self.q_prev = robot.arm_positions()
        self.t_prev = 0.0
        self.q_next, self.t_next = self.q_prev, 0.0
        return True

    def _point(self, t):
        s = smooth(t / self.duration)
        (p0, q0), (p1, q1) = self.start_local, self.goal_local
        return tuple(a + s * (b - a) for a, b in zip(p0, p1, strict=True)), _slerp(q0, q1, s)

    def _step(self, dt):
        robot = self.robot
        t = self.elapsed
        if t >= self.t_next and self.t_next < self.duration + self.ik_period:
            self.q_prev, self.t_prev = self.q_next, self.t_next
            self.t_next = min(self.t_next + self.ik_period, self.duration)
            if self.t_next <= self.t_prev:
                self.t_next = self.duration + self.ik_period   # at the goal: no more solutions
            else:
                last = self.t_next >= self.duration
                self.q_next = robot.ik.solve(self.q_prev, self._point(self.t_next), iterations=8 if last else 3)[0]
        span = self.t_next - self.t_prev
        w = 1.0 if span <= 0 or t >= self.t_next else (t - self.t_prev) / span
        robot.arm_target = [a + w * (b - a) for a, b in zip(self.q_prev, self.q_next, strict=True)]
        position, orientation = robot.tool_pose()
        dp = math.dist(position, self.target[0])
        da = geo.q_angle(geo.q_multiply(geo.q_conjugate(orientation), self.target[1]))
        self.feedback = ((position, orientation), dp, robot.wrench.force)
        if t >= self.duration:
            if dp <= self.tolerance[0] and da <= self.tolerance[1]:
                self.finish(SUCCEEDED, f"reached the pose within {dp * 1000:.1f} mm")
            elif t > self.duration + 1.5:
                robot.hold_here()
                self.finish(ABORTED, f"blocked: the tool is {dp * 1000:.0f} mm and {da:.2f} rad from the pose")

    def _result(self):
        return self.robot.tool_pose()


class GripperMotion(Motion):
    """Opens or closes the gripper to ``width`` (m, 0 to 0.08) with at most ``effort`` (N per finger).

    Closing ends when the fingers reach the width or stop on something; an object touched by both fingers is
    then grasped (``grasps.attach``). Opening releases what is held first.

    Args:
        grasps: the simulation's ``Grasps``.
    """

    channel = "gripper"

    def __init__(self, robot, grasps, width, effort=40.0):
        super().__init__(robot)
        self.grasps = grasps
        self.width, self.effort = float(width), float(effort)
        self.stalled = False

    def _start(self):
        if not 0.0 <= self.width <= FINGER_MAX_WIDTH:
            return self.abort(f"width {self.width:.3f} m is outside [0, {FINGER_MAX_WIDTH}]")
        if self.effort <= 0.0:
            return self.abort(f"effort {self.effort:.1f} N must be positive")
        self.closing = self.width < self.robot.finger_width() - 1e-4
        if not self.closing:
            self.grasps.release(self.robot)
        self.robot.finger_target = self.width / 2
        self.robot.finger_force = self.effort
        self.last_width, self.still = self.robot.finger_width(), 0.0
        self.stalled = False
        return True

    def _step(self, dt):
        width = self.robot.finger_width()
        moving = abs(width - self.last_width) > 2e-6   # 0.5 mm/s
        self.last_width = width
        self.still = 0.0 if moving else self.still + dt
        self.feedback = (width, self.effort)
        reached = abs(width - self.width) < 1e-3
        if reached or (self.elapsed > 0.2 and self.still > 0.15):
            self.stalled = not reached
            if self.closing:
                held = self.grasps.attach(self.robot)
                if held:  # the constraint holds it now: stop squeezing (no penetration to kick it out at release)
                    self.robot.finger_target = max(width / 2 - 0.0005, 0.0)
                what = f"holding {held}" if held else "nothing between the fingers"
                self.finish(SUCCEEDED, f"closed to {width * 1000:.1f} mm, {what}")
            else:
                self.finish(SUCCEEDED, f"opened to {width * 1000:.1f} mm")
        elif self.elapsed > 3.0:
            self.finish(ABORTED, f"the fingers did not settle (at {width * 1000:.1f} mm)")

    def _result(self):
        return (self.robot.finger_width(), self.effort, self.stalled, self.grasps.held(self.robot))
