"""Did it work? Where an object is in the simulation (its perception frame on tf) and in the world model (its
element's frame, published by the spatial reasoner), and whether it rests in a container.
"""

import math
import time

import rospy

__all__ = ["ObjectCheck", "at_rest", "check_in_container", "frame_position"]

TOLERANCE_CENTRE = 0.03
"""Metres: an object counts as placed when it rests this close to the container's centre (horizontally)."""
TOLERANCE_WORLD_MODEL = 0.01
"""Metres: the world model agrees with the simulation when the two poses are this close."""


def frame_position(tf, frame, parent="map", timeout=1.0):
    """(x, y, z) of ``frame`` in ``parent`` from tf (latest), or None."""
    try:
        t = tf.lookup_transform(parent, frame, rospy.Time(0), rospy.Duration(timeout)).transform.translation
    except Exception:  # tf2 lookup errors: not on tf
        return None
    return t.x, t.y, t.z


def at_rest(tf, frame, timeout=5.0, still=0.5, tolerance=0.0005):
    """Waits until ``frame`` moves less than ``tolerance`` m over ``still`` s; returns True, or False on timeout."""
    deadline = time.monotonic() + timeout
    last = frame_position(tf, frame)
    since = time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = frame_position(tf, frame)
        if now is None or last is None or math.dist(now, last) > tolerance:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= still:
            return True
    return False


class ObjectCheck:
    """The outcome for one object that should be in one container.

    Attributes:
        ok: it rests inside the container within ``TOLERANCE_CENTRE`` of its centre, the world model has it in
            that container and its pose there within ``TOLERANCE_WORLD_MODEL``.
        error: metres from the container's centre (horizontal), None when unknown.
        model_error: metres between the world model's pose and the simulation's, None when unknown.
        why: what is wrong ("" when ok).
    """

    def __init__(self, ok, error, model_error, why, text):
        self.ok, self.error, self.model_error, self.why, self.text = ok, error, model_error, why, text


def _prop(element, key):
    return element.getProperty(key).value if element.hasProperty(key, not_none=True) else None


def check_in_container(wmi, tf, obj_id, container_id, inner_half=0.1, height=0.06):
    """Checks that the object ``obj_id`` rests in the container ``container_id`` (simulation and world model)."""
    obj, container = wmi.get_element(obj_id), wmi.get_element(container_id)
    name, cname = _prop(obj, "skiros:PerceptionFrameId"), _prop(container, "skiros:PerceptionFrameId")
    if not name or not cname:
        return ObjectCheck(False, None, None, f"{obj_id} or {container_id} has no skiros:PerceptionFrameId", "")
    resting = at_rest(tf, name)
    where, centre = frame_position(tf, name), frame_position(tf, cname)
    believed = frame_position(tf, obj.id)
    if where is None or centre is None:
        return ObjectCheck(False, None, None, f"{name} or {cname} is not on tf (is the simulator running?)", "")
    error = math.dist(where[:2], centre[:2])
    model_error = math.dist(where, believed) if believed is not None else None
    inside = error < inner_half and centre[2] - 0.005 < where[2] < centre[2] + height
    in_model = obj.hasRelation(container.id, "skiros:contain", "-1")
    text = f"{obj.label} {'is' if inside else 'is not'} in {container.label}, {error:.3f} m from its centre"
    if model_error is not None:
        text += f"; the world model's pose is {model_error:.3f} m from the simulation's"
    problems = []
    if not resting:
        problems.append(f"{name} is still moving")
    if not inside:
        problems.append(f"{name} is not inside {cname} (at {where[0]:.3f}, {where[1]:.3f}, {where[2]:.3f})")
    elif error > TOLERANCE_CENTRE:
        problems.append(f"{name} is {error:.3f} m from the centre of {cname} (more than {TOLERANCE_CENTRE} m)")
    if not in_model:
        parents = [r["src"] for r in obj.getRelations(pred="skiros:contain", obj="-1")]
        problems.append(f"the world model has {obj.label} in {', '.join(parents) or 'nothing'}, not in "
                        f"{container.label}")
    if model_error is None:
        problems.append(f"the world model's frame {obj.id} is not on tf")
    elif model_error > TOLERANCE_WORLD_MODEL:
        problems.append(f"the world model's pose of {obj.label} is {model_error:.3f} m from the simulation's")
    return ObjectCheck(not problems, error, model_error, "; ".join(problems), text)
