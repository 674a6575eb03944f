"""The spatial reasoner's data codes (reference §4.7): ``element.getData(":Pose")`` and friends, read from and
written to the element's pose, size and frame properties. Plain functions on an Element; the ROS message codes
(``:PoseMsg``, ``:PoseStampedMsg``, ``:TransformMsg``) import geometry_msgs when used.
"""

from __future__ import annotations

import math

import skiros2_common.tools.logger as log
from skiros2_common.core import geometry as geo
from skiros2_common.core.vocabulary import (
    BASE_FRAME_ID,
    FRAME_ID,
    ORIENTATION_KEYS,
    POSITION_KEYS,
    SIZE_KEYS,
    TF_TIME_STAMP,
)

__all__ = ["DATA_CODES", "get_data", "has_data", "set_data"]

_TAG = "AauSpatialReasoner"
DATA_CODES = (":Position", ":Orientation", ":OrientationEuler", ":Pose", ":Size",
              ":PoseMsg", ":PoseStampedMsg", ":TransformMsg")


def text(element, key):
    """The first value of a string property, or "" (missing, empty, not a string)."""
    prop = element._properties.get(key)
    value = prop.value if prop is not None and prop.values else None
    return value if isinstance(value, str) and value else ""


def set_floats(element, keys, values):
    """:func:`skiros2_common.core.geometry.set_floats`, logging (not raising) a wrong number of values."""
    try:
        geo.set_floats(element, keys, values)
    except ValueError as e:
        log.error(_TAG, f"{element.printState()}: {e}. Ignored.")


def has_data(element, code):
    if code == ":Position":
        keys = POSITION_KEYS
    elif code in (":Orientation", ":OrientationEuler"):
        keys = ORIENTATION_KEYS
    elif code in (":Pose", ":PoseMsg"):
        keys = POSITION_KEYS + ORIENTATION_KEYS
    elif code in (":PoseStampedMsg", ":TransformMsg"):
        return geo.is_finite(geo.element_values(element, POSITION_KEYS + ORIENTATION_KEYS)) and \
            bool(text(element, BASE_FRAME_ID))
    elif code == ":Size":
        keys = SIZE_KEYS
    else:
        log.error(_TAG, f"hasData: unknown code '{code}' (known: {', '.join(DATA_CODES)})")
        return False
    return geo.is_finite(geo.element_values(element, keys))


def get_data(element, code):
    """``:Position`` [x, y, z], ``:Orientation`` [x, y, z, w], ``:OrientationEuler`` [r, p, y],
    ``:Pose`` ([x, y, z], [x, y, z, w]), ``:Size`` [x, y, z] (None for missing values);
    ``:PoseMsg``, ``:PoseStampedMsg``, ``:TransformMsg`` (None without a pose)."""
    values = geo.element_values
    if code == ":Position":
        return values(element, POSITION_KEYS)
    if code == ":Orientation":
        return values(element, ORIENTATION_KEYS)
    if code == ":OrientationEuler":
        q = values(element, ORIENTATION_KEYS)
        if not geo.is_finite(q):
            return [None, None, None]
        try:
            return list(geo.euler_from_quaternion(q))
        except ValueError:
            return [None, None, None]
    if code == ":Pose":
        return (values(element, POSITION_KEYS), values(element, ORIENTATION_KEYS))
    if code == ":Size":
        return values(element, SIZE_KEYS)
    if code in (":PoseMsg", ":PoseStampedMsg", ":TransformMsg"):
        return _make_msg(element, code)
    log.error(_TAG, f"getData: unknown code '{code}' (known: {', '.join(DATA_CODES)})")
    return None


def _make_msg(element, code):
    from geometry_msgs.msg import Pose, PoseStamped, TransformStamped
    p = geo.element_values(element, POSITION_KEYS)
    q = geo.element_values(element, ORIENTATION_KEYS)
    if not geo.is_finite(p):
        return None
    if not geo.is_finite(q):
        q = geo.IDENTITY_Q
    if code == ":TransformMsg":
        msg = TransformStamped()
        header = msg.header
        msg.child_frame_id = text(element, FRAME_ID) or element.id
        t, r = msg.transform.translation, msg.transform.rotation
    else:
        pose = Pose()
        t, r = pose.position, pose.orientation
        if code == ":PoseMsg":
            msg, header = pose, None
        else:
            msg = PoseStamped(pose=pose)
            header = msg.header
    t.x, t.y, t.z = (float(v) for v in p)
    r.x, r.y, r.z, r.w = (float(v) for v in q)
    if header is not None:
        header.frame_id = text(element, BASE_FRAME_ID)
        stamp = geo.element_values(element, (TF_TIME_STAMP,))[0]
        if isinstance(stamp, (int, float)) and math.isfinite(stamp) and stamp > 0:
            import genpy
            header.stamp = genpy.Time.from_sec(float(stamp))
    return msg


def set_data(element, data, code):
    """Sets the backing properties from a data code's value (see :func:`get_data`)."""
    if code == ":Position":
        set_floats(element, POSITION_KEYS, data)
    elif code == ":Orientation":
        set_floats(element, ORIENTATION_KEYS, data)
    elif code == ":OrientationEuler":
        set_floats(element, ORIENTATION_KEYS, geo.quaternion_from_euler(*data))
    elif code == ":Pose":
        set_floats(element, POSITION_KEYS, data[0])
        set_floats(element, ORIENTATION_KEYS, data[1])
    elif code == ":Size":
        set_floats(element, SIZE_KEYS, data)
    elif code in (":PoseMsg", ":PoseStampedMsg"):
        pose = data.pose if code == ":PoseStampedMsg" else data
        set_floats(element, POSITION_KEYS, (pose.position.x, pose.position.y, pose.position.z))
        o = pose.orientation
        set_floats(element, ORIENTATION_KEYS, (o.x, o.y, o.z, o.w))
        if code == ":PoseStampedMsg":
            _set_header(element, data.header)
    elif code == ":TransformMsg":
        t, r = data.transform.translation, data.transform.rotation
        set_floats(element, POSITION_KEYS, (t.x, t.y, t.z))
        set_floats(element, ORIENTATION_KEYS, (r.x, r.y, r.z, r.w))
        _set_header(element, data.header)
    else:
        log.error(_TAG, f"setData: unknown code '{code}' (known: {', '.join(DATA_CODES)})")


def _set_header(element, header):
    if header.frame_id:
        element.setProperty(BASE_FRAME_ID, header.frame_id, "xsd:string")
    stamp = header.stamp.to_sec()
    element.setProperty(TF_TIME_STAMP, stamp if stamp > 0 else None, "xsd:double")
