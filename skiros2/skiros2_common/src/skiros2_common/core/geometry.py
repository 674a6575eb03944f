"""Poses of world-model elements and the rigid-transform math on them, in plain Python (no numpy, no ROS).

Conventions (those of geometry_msgs and tf):

- a position is ``(x, y, z)``, an orientation a unit quaternion ``(x, y, z, w)``, Euler angles ``(roll, pitch,
  yaw)`` about the static axes x, y, z (tf's ``sxyz``: ``R = Rz(yaw) Ry(pitch) Rx(roll)``);
- a pose ``(p, q)`` of frame B in frame A maps a point of B to A: ``x_A = R(q) x_B + p``.

An element's pose is its ``skiros:Position*`` and ``skiros:Orientation*`` properties, expressed in the frame
named by its ``skiros:BaseFrameId``; its own frame is ``skiros:FrameId`` (its id). The spatial reasoner, the
world model's RViz markers and the world-model primitives all read and write poses through this module.
"""

from __future__ import annotations

import math

from .vocabulary import BASE_FRAME_ID, ORIENTATION_KEYS, POSITION_KEYS, SIZE_KEYS

__all__ = ["IDENTITY", "IDENTITY_Q", "compose", "element_pose", "element_size", "element_values",
           "euler_from_quaternion", "invert", "is_finite", "poses_close", "q_angle", "q_conjugate", "q_multiply",
           "q_normalize", "q_rotate", "quaternion_from_euler", "relative", "set_element_pose", "set_floats"]

IDENTITY_Q = (0.0, 0.0, 0.0, 1.0)
IDENTITY = ((0.0, 0.0, 0.0), IDENTITY_Q)


# --- quaternions ----------------------------------------------------------------------------------

def q_normalize(q):
    """The unit quaternion of ``q``. Raises ValueError: ``q`` has (almost) zero length or is not finite."""
    n = math.sqrt(sum(c * c for c in q))
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError(f"quaternion {tuple(q)} has no direction (length {n})")
    return tuple(c / n for c in q)


def q_multiply(a, b):
    """Hamilton product ``a * b`` (rotation b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def q_conjugate(q):
    """The inverse rotation of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


def q_rotate(q, v):
    """The vector ``v`` rotated by the unit quaternion ``q``."""
    x, y, z, w = q
    vx, vy, vz = v
    # t = 2 * cross(q.xyz, v); v' = v + w * t + cross(q.xyz, t)
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


def q_angle(q):
    """The rotation angle of a quaternion, in [0, pi]: ``2 acos |w|`` of its unit quaternion."""
    w = abs(q_normalize(q)[3])
    return 2.0 * math.acos(min(1.0, w))


def quaternion_from_euler(roll, pitch, yaw):
    """The quaternion ``(x, y, z, w)`` of static-axes roll, pitch, yaw (tf's ``sxyz``)."""
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    cy, sy = math.cos(yaw / 2.0), math.sin(yaw / 2.0)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def euler_from_quaternion(q):
    """Static-axes ``(roll, pitch, yaw)`` of a quaternion (tf's ``sxyz``); pitch in [-pi/2, pi/2]."""
    x, y, z, w = q_normalize(q)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sinp = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(sinp)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


# --- rigid transforms -----------------------------------------------------------------------------

def compose(a, b):
    """The pose ``a * b``: b expressed in a's parent frame (a = pose of B in A, b = pose of C in B)."""
    (pa, qa), (pb, qb) = a, b
    r = q_rotate(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), q_multiply(qa, qb))


def invert(a):
    """The inverse pose: if ``a`` is the pose of B in A, the pose of A in B."""
    p, q = a
    qi = q_conjugate(q)
    r = q_rotate(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def relative(a, b):
    """The pose of b in a's frame, when both are poses in the same frame: ``inv(a) * b``."""
    return compose(invert(a), b)


def is_finite(values):
    """True if every value is a finite number (no None, no NaN)."""
    try:
        return all(v is not None and math.isfinite(v) for v in values)
    except TypeError:
        return False


def poses_close(a, b, position_tolerance=1e-6, orientation_tolerance=1e-5):
    """True if two poses differ by no more than the tolerances (per coordinate, quaternion sign aware)."""
    (pa, qa), (pb, qb) = a, b
    if any(abs(x - y) > position_tolerance for x, y in zip(pa, pb, strict=True)):
        return False
    if all(abs(x - y) <= orientation_tolerance for x, y in zip(qa, qb, strict=True)):
        return True
    return all(abs(x + y) <= orientation_tolerance for x, y in zip(qa, qb, strict=True))


# --- element poses --------------------------------------------------------------------------------

def element_values(element, keys) -> list:
    """The first value of each property (None where missing or empty)."""
    out = []
    for key in keys:
        prop = element._properties.get(key)  # hot path (the reasoner's 25 Hz loop): no hasProperty/getProperty
        out.append(prop.value if prop is not None and prop.values else None)
    return out


def element_pose(element):
    """``((x, y, z), (qx, qy, qz, qw))`` of an element in its BaseFrameId, or None without a finite position.

    A missing, non-finite or zero orientation is the identity; the quaternion is normalised."""
    p = element_values(element, POSITION_KEYS)
    if not is_finite(p):
        return None
    raw = element_values(element, ORIENTATION_KEYS)
    try:
        q = q_normalize(raw) if is_finite(raw) else IDENTITY_Q
    except ValueError:
        q = IDENTITY_Q
    return (tuple(float(v) for v in p), q)


def element_size(element, default=None):
    """``(x, y, z)`` of the element's size; a missing axis is ``default``."""
    return tuple(default if v is None else float(v) for v in element_values(element, SIZE_KEYS))


def set_floats(element, keys, values):
    """Set each property to one float (None: a typed empty property). Raises ValueError: wrong length."""
    values = list(values)
    if len(values) != len(keys):
        raise ValueError(f"{len(keys)} values expected for {', '.join(keys)}, got {values!r}")
    for key, value in zip(keys, values, strict=True):
        element.setProperty(key, None if value is None else float(value), "xsd:double")


def set_element_pose(element, pose, base_frame=None):
    """Write a pose into the element's Position and Orientation properties (and BaseFrameId, if given)."""
    set_floats(element, POSITION_KEYS, pose[0])
    set_floats(element, ORIENTATION_KEYS, pose[1])
    if base_frame is not None:
        element.setProperty(BASE_FRAME_ID, base_frame, "xsd:string")
