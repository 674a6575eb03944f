"""The spatial reasoner's relations, free of ROS: Allen intervals and box relations.

Poses and the rigid-transform math are :mod:`skiros2_common.core.geometry` (re-exported here for the code that
imported them from this module). An interval relation reads "subject R object": ``:pX`` means the subject's
extent on the x axis precedes the object's.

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

from skiros2_common.core.geometry import (  # noqa: F401 - re-exported: the transform math used to live here
    IDENTITY_Q,
    compose,
    euler_from_quaternion,
    invert,
    is_finite,
    poses_close,
    q_angle,
    q_conjugate,
    q_multiply,
    q_normalize,
    q_rotate,
    quaternion_from_euler,
    relative,
)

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
