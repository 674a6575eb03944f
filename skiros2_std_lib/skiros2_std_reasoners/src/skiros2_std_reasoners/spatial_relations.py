"""The spatial reasoner's math, free of ROS: quaternions, rigid transforms, Allen intervals, box relations.

Conventions:

- A position is ``(x, y, z)``, an orientation a unit quaternion ``(x, y, z, w)`` (the order of
  geometry_msgs and tf), Euler angles are ``(roll, pitch, yaw)`` about the static axes x, y, z
  (tf's default ``sxyz``: ``R = Rz(yaw) Ry(pitch) Rx(roll)``).
- A pose ``(p, q)`` of frame B in frame A maps a point in B to A: ``x_A = R(q) x_B + p``.
- An interval relation reads "subject R object": ``:pX`` means the subject's extent on the x axis
  precedes the object's.

Allen's 13 interval relations (``a`` = subject interval, ``b`` = object interval):

==== ======================== ==== ==========================
code meaning                  code meaning
==== ======================== ==== ==========================
p    a ends before b starts   pi   b ends before a starts
m    a ends where b starts    mi   b ends where a starts
o    a overlaps b's start     oi   b overlaps a's start
s    a starts b (a shorter)   si   b starts a (b shorter)
d    a during b               di   b during a
f    a finishes b (a shorter) fi   b finishes a (b shorter)
eq   same interval
==== ======================== ==== ==========================
"""

import math

ALLEN_CODES = ("p", "pi", "m", "mi", "o", "oi", "s", "si", "d", "di", "f", "fi", "eq")
"""The 13 Allen interval relations."""

AXES = ("X", "Y", "Z")

ORIENTATION_RELATIONS = (":pA", ":eqA")
"""Orientation: ``:eqA`` when the relative rotation angle is at most ``ANGLE_TOLERANCE``, else ``:pA``."""

SPATIAL_RELATIONS = tuple(f":{code}{axis}" for axis in AXES for code in ALLEN_CODES) + ORIENTATION_RELATIONS
"""Every relation the spatial reasoner computes: 13 per axis and 2 for orientation (41)."""

UNKNOWN = ":unknownT"
"""Returned alone when a relation cannot be computed (a pose or a transform is missing)."""

ABS_TOLERANCE = 1e-3
"""Interval ends closer than this (metres) are equal."""
REL_TOLERANCE = 1e-6
"""... or closer than this fraction of their magnitude."""
ANGLE_TOLERANCE = 0.05
"""Rotations up to this angle (radians) count as the same orientation."""

IDENTITY_Q = (0.0, 0.0, 0.0, 1.0)


# --- quaternions ----------------------------------------------------------------------------------

def q_normalize(q):
    """The unit quaternion of ``q``.

    Raises:
        ValueError: ``q`` has (almost) zero length or is not finite.
    """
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


# --- Allen intervals ------------------------------------------------------------------------------

def _eq(x, y, abs_tol, rel_tol):
    return math.isclose(x, y, rel_tol=rel_tol, abs_tol=abs_tol)


def allen_relation(a, b, abs_tol=ABS_TOLERANCE, rel_tol=REL_TOLERANCE):
    """The Allen relation of interval ``a`` to interval ``b`` and its metric.

    Args:
        a, b: ``(start, end)`` with start <= end.
        abs_tol, rel_tol: ends that are ``math.isclose`` with these tolerances are equal.

    Returns:
        (code, metric): code in :data:`ALLEN_CODES`; the metric is the gap between the intervals for
        ``p``/``pi``, 0 for ``m``/``mi``, and the length of their overlap for the others.
    """
    a0, a1 = a
    b0, b1 = b
    if _eq(a0, b0, abs_tol, rel_tol) and _eq(a1, b1, abs_tol, rel_tol):
        code = "eq"
    elif _eq(a1, b0, abs_tol, rel_tol):
        code = "m"
    elif _eq(b1, a0, abs_tol, rel_tol):
        code = "mi"
    elif a1 < b0:
        return "p", b0 - a1
    elif b1 < a0:
        return "pi", a0 - b1
    elif _eq(a0, b0, abs_tol, rel_tol):
        code = "s" if a1 < b1 else "si"
    elif _eq(a1, b1, abs_tol, rel_tol):
        code = "f" if a0 > b0 else "fi"
    elif a0 < b0:
        code = "o" if a1 < b1 else "di"
    else:
        code = "oi" if a1 > b1 else "d"
    if code in ("m", "mi"):
        return code, 0.0
    return code, max(0.0, min(a1, b1) - max(a0, b0))


def box_relations(sub_size, obj_position, obj_size, obj_orientation=IDENTITY_Q, with_metrics=False,
                  abs_tol=ABS_TOLERANCE, rel_tol=REL_TOLERANCE, angle_tol=ANGLE_TOLERANCE):
    """Relations between two boxes, the object's pose given in the subject's frame.

    The subject box is centred at the origin with ``sub_size``; the object box is centred at
    ``obj_position`` with ``obj_size``, aligned with the subject's axes (its orientation is not applied
    to the box, as in the original SkiROS2; it only gives the orientation relation).

    Returns:
        ``[':<code>X', ':<code>Y', ':<code>Z', ':eqA' or ':pA']``, or with_metrics
        ``[[relation, metric], ...]`` (interval metrics of :func:`allen_relation`; the rotation angle
        for the orientation relation).
    """
    out = []
    for i, axis in enumerate(AXES):
        hs, ho = abs(sub_size[i]) / 2.0, abs(obj_size[i]) / 2.0
        code, metric = allen_relation((-hs, hs), (obj_position[i] - ho, obj_position[i] + ho), abs_tol, rel_tol)
        out.append([f":{code}{axis}", metric])
    angle = q_angle(obj_orientation)
    out.append([":eqA" if angle <= angle_tol else ":pA", angle])
    return out if with_metrics else [r for r, _ in out]


def size_or_zero(size):
    """A size vector with missing values as 0 (a point)."""
    return tuple(0.0 if v is None else float(v) for v in size)
