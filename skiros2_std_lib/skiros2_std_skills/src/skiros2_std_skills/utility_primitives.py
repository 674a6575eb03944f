"""The utility primitives of the standard library: wait, counter and the world-model (wm_*) primitives.

Each skill is a description (CamelCase, parameters and conditions) and an implementation (snake_case),
as in the original SkiROS2:

=====================  ==========================================================  ===================================
description            parameters (plus the implicit inferred ``Robot``)           implementations
=====================  ==========================================================  ===================================
``Wait``               Duration (float, 0.0)                                       ``wait``
``WmSetRelation``      Src, Relation (str), Dst, RelationState (bool, True)        ``wm_set_relation``
``WmSetProperties``    Src, Properties (dict)                                      ``wm_set_properties``
``WmMoveObject``       StartLocation (inferred), TargetLocation (optional),        ``wm_move_object``,
                       Object, Relation ("skiros:contain")                         ``wm_move_and_transform_object``
``Counter``            CountTarget (int)                                           ``counter``
=====================  ==========================================================  ===================================

The wm_* primitives need the world model interface they were initialised with (``init(wmi)``).
"""

import time

from skiros2_common.core import geometry as geo
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import SELF, Element
from skiros2_world_model.core.world_model_abstract_interface import WmException

try:
    import rospy
except ImportError:  # pragma: no cover - rospy is installed wherever skills run
    rospy = None

__all__ = [
    "Counter",
    "Wait",
    "WmMoveObject",
    "WmSetProperties",
    "WmSetRelation",
    "counter",
    "wait",
    "wm_move_and_transform_object",
    "wm_move_object",
    "wm_set_properties",
    "wm_set_relation",
]


# ================================================================================================
# Wait
# ================================================================================================
class Wait(SkillDescription):
    """Wait ``Duration`` seconds."""

    def createDescription(self):
        self.addParam("Duration", 0.0, ParamTypes.Required, description="seconds to wait")


def _now():
    """ROS time (simulated time included) in a ROS node, wall time elsewhere."""
    if rospy is not None and rospy.core.is_initialized():
        return rospy.get_time()
    return time.time()


class wait(PrimitiveBase):
    """Running until ``Duration`` seconds have passed since the start (ROS time in a node); preempt → success."""

    def createDescription(self):
        self.setDescription(Wait(), self.__class__.__name__)

    def onStart(self):
        self._started = _now()
        return True

    def onPreempt(self):
        return self.success("Done")

    def execute(self):
        duration = self.params["Duration"].value or 0.0
        if _now() - self._started >= duration:
            return self.success("Done")
        return self.step(f"Waiting {duration}")


# ================================================================================================
# Counter
# ================================================================================================
class Counter(SkillDescription):
    """Count ticks up to ``CountTarget``."""

    def createDescription(self):
        self.addParam("CountTarget", int, ParamTypes.Required, description="ticks to count")


class counter(PrimitiveBase):
    """One count per tick: step ``"count/target"`` until the target, then success."""

    def createDescription(self):
        self.setDescription(Counter(), self.__class__.__name__)

    def onStart(self):
        target = self.params["CountTarget"].value
        if target is None:
            return self.startError("CountTarget is not set", -1)
        self._count = 0
        return True

    def execute(self):
        target = self.params["CountTarget"].value
        self._count += 1
        if self._count >= target:
            return self.success(f"{self._count}/{target}")
        return self.step(f"{self._count}/{target}")


# ================================================================================================
# World model primitives
# ================================================================================================
def _write(skill, update, element, keys):
    """Writes an element with ``update``; returns the skill's failure when the world model refuses it, else None.

    On a refusal the element params ``keys`` are read back from the world model (or unset when the world model
    has no such element), so that the primitive's write-back after the tick does not send the refused change again.
    """
    try:
        refused = update(element) == -1
        reason = ""
    except WmException as e:
        refused, reason = True, f": {e}"
    if not refused:
        return None
    for key in keys:
        param = skill.params[key]
        try:
            param.setValue(skill._wmi.get_element(param.value.id))
        except WmException:
            param.unset()
    return skill.fail(f"The world model refused the update of {element.id}{reason}", -1)


class WmSetRelation(SkillDescription):
    """Set (RelationState True) or remove (False) the relation ``Src Relation Dst`` in the world model."""

    def createDescription(self):
        self.addParam("Src", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Relation", str, ParamTypes.Required, description="the predicate, e.g. skiros:at")
        self.addParam("Dst", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("RelationState", True, ParamTypes.Required, description="True sets, False removes")


def _require_wmi(skill):
    if skill._wmi is None:
        return skill.fail(f"{skill.label or skill.type} needs a world model interface (init(wmi))", -1)
    return None


class wm_set_relation(PrimitiveBase):
    """Sets or removes ``Src Relation Dst`` on both elements and writes both to the world model.

    Setting uses ``Element.setRelation`` on both sides, as the original does: Src's other ``Relation``
    relations (Src as subject) and Dst's other ``Relation`` relations (Dst as object) are replaced, which
    suits functional relations such as ``skiros:at``. Fails (-1) if Src and Dst are the same element.
    """

    def createDescription(self):
        self.setDescription(WmSetRelation(), self.__class__.__name__)

    def execute(self):
        failed = _require_wmi(self)
        if failed:
            return failed
        src = self.params["Src"].value
        rel = self.params["Relation"].value
        dst = self.params["Dst"].value
        state = self.params["RelationState"].value
        if src is None or dst is None or not src.id or not dst.id:
            return self.fail("Src and Dst must be elements of the world model", -1)
        if src.id == dst.id:
            return self.fail(f"Src and Dst are the same element ({src.id})", -1)
        if not rel:
            return self.fail("Relation is not set", -1)
        if state:
            src.setRelation(SELF, rel, dst.id)
            dst.setRelation(src.id, rel, SELF)
        else:
            for subj, obj in ((SELF, dst.id), (src.id, dst.id)):
                src.removeRelation({"src": subj, "type": rel, "dst": obj})
            for subj, obj in ((src.id, SELF), (src.id, dst.id)):
                dst.removeRelation({"src": subj, "type": rel, "dst": obj})
        for e in (src, dst):
            refused = _write(self, self._wmi.update_element, e, ("Src", "Dst"))
            if refused:
                return refused
        return self.success(f"{src.id} {rel} {dst.id}" + ("" if state else " removed"))


class WmSetProperties(SkillDescription):
    """Set properties of an element: ``Properties`` maps property keys to values (a value or a list)."""

    def createDescription(self):
        self.addParam("Src", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Properties", dict, ParamTypes.Required, description="property key -> value(s)")


class wm_set_properties(PrimitiveBase):
    """``setProperty`` for each pair of ``Properties``, then ``update_element_properties``."""

    def createDescription(self):
        self.setDescription(WmSetProperties(), self.__class__.__name__)

    def execute(self):
        failed = _require_wmi(self)
        if failed:
            return failed
        src = self.params["Src"].value
        props = self.params["Properties"].value
        if src is None or not src.id:
            return self.fail("Src must be an element of the world model", -1)
        if props is None:
            return self.fail("Properties is not set", -1)
        for key, value in props.items():
            src.setProperty(key, value)
        refused = _write(self, self._wmi.update_element_properties, src, ("Src",))
        if refused:
            return refused
        return self.success(f"Updated {src.id}: {props}")


class WmMoveObject(SkillDescription):
    """Move ``Object`` from ``StartLocation`` (inferred: its spatial parent) to ``TargetLocation``."""

    def createDescription(self):
        self.addParam("StartLocation", Element("sumo:Object"), ParamTypes.Inferred)
        self.addParam("TargetLocation", Element("sumo:Object"), ParamTypes.Optional)
        self.addParam("Object", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Relation", "skiros:contain", ParamTypes.Required,
                      description="the relation from the target to the object")
        self.addPreCondition(self.getRelationCond("StartContainObj", "skiros:spatiallyRelated",
                                                  "StartLocation", "Object", True))


def _move_object(skill):
    """The move of WmMoveObject; returns (start, target, object), or a State on failure."""
    failed = _require_wmi(skill)
    if failed:
        return failed
    params = skill.params
    start = params["StartLocation"].value
    target = params["TargetLocation"].value
    obj = params["Object"].value
    rel = params["Relation"].value
    if obj is None or not obj.id:
        return skill.fail("Object must be an element of the world model", -1)
    if target is None or not target.id:
        target = start
    if target is None or not target.id:
        return skill.fail("Neither TargetLocation nor StartLocation is set", -1)
    if target.id == obj.id:
        return skill.fail(f"Cannot move {obj.id} into itself", -1)
    spatial = list(skill._wmi.get_sub_properties("skiros:spatiallyRelated"))
    if "skiros:spatiallyRelated" not in spatial:
        spatial.append("skiros:spatiallyRelated")
    # the object's side, and the local copies of both locations, so that any order of writing them is right
    obj.removeRelations(obj.getRelations(pred=spatial, obj=SELF) + obj.getRelations(pred=spatial, obj=obj.id))
    obj.setRelation(target.id, rel, SELF)
    if start is not None and start.id:
        start.removeRelations(start.getRelations(subj=SELF, pred=spatial, obj=obj.id))
        start.setProperty("skiros:ContainerState", "Empty")
    target.addRelation(SELF, rel, obj.id)
    target.setProperty("skiros:ContainerState", "Full")
    return start, target, obj


class _WmMoveObjectBase(PrimitiveBase):
    """What the two WmMoveObject implementations share (it has subclasses, so the loader never registers it)."""

    def createDescription(self):
        self.setDescription(WmMoveObject(), self.__class__.__name__)

    def onEnd(self):
        self.params["StartLocation"].unset()
        return True


class wm_move_object(_WmMoveObjectBase):
    """Re-points the object's spatial parent relation to TargetLocation (StartLocation when unset).

    The object's relations of ``skiros:spatiallyRelated`` (and sub-properties) towards it are replaced by
    ``TargetLocation Relation Object``; StartLocation gets ``skiros:ContainerState`` Empty, the target Full.
    The changed elements are written back through the params (the primitive's auto-sync after the tick).
    ``onEnd`` unsets StartLocation, so that the next run grounds it again.
    """

    def execute(self):
        moved = _move_object(self)
        if not isinstance(moved, tuple):
            return moved
        start, target, obj = moved
        return self.success(f"{obj.id} moved from {start.id if start is not None else '?'} to {target.id}.")


class wm_move_and_transform_object(_WmMoveObjectBase):
    """``wm_move_object``, and the object's pose re-expressed in the target's frame.

    The object's pose (``skiros:Position*``/``Orientation*`` in ``skiros:BaseFrameId``) is transformed into
    the target's ``skiros:FrameId`` through the chain of frames in the world model (a frame is the
    ``FrameId`` of an element whose pose is given in its ``BaseFrameId``; a frame without element, such as
    ``map``, is a root), and ``BaseFrameId`` becomes the target's frame. An object without a pose only gets
    the new ``BaseFrameId``. Fails when the two frames have no common root in the world model.
    """

    def execute(self):
        moved = _move_object(self)
        if not isinstance(moved, tuple):
            return moved
        start, target, obj = moved
        target_frame = _first(target, "skiros:FrameId") or target.id
        base_frame = _first(obj, "skiros:BaseFrameId")
        pose = geo.element_pose(obj)
        if pose is not None and base_frame and base_frame != target_frame:
            try:
                t_root_base, root_a = _frame_to_root(self._wmi, base_frame, obj.id)
                t_root_target, root_b = _frame_to_root(self._wmi, target_frame, obj.id)
            except ValueError as e:
                return self.fail(str(e), -1)
            if root_a != root_b:
                return self.fail(f"Cannot express {obj.id} in {target_frame}: frame {base_frame} is under "
                                 f"{root_a}, {target_frame} under {root_b} in the world model", -1)
            p, q = geo.compose(geo.invert(t_root_target), geo.compose(t_root_base, pose))
            geo.set_element_pose(obj, (p, q if q[3] >= 0 else tuple(-c for c in q)))  # one sign: w >= 0
        obj.setProperty("skiros:BaseFrameId", target_frame)
        return self.success(f"{obj.id} moved from {start.id if start is not None else '?'} to {target.id} "
                            f"(pose in {target_frame}).")


# --- frames in the world model ------------------------------------------------------------------

def _first(element, key):
    if not element.hasProperty(key):
        return None
    return element.getProperty(key).value


def _frame_element(wmi, frame):
    """The element whose FrameId is ``frame`` (frames are element ids in SkiROS2), or None."""
    if not wmi.is_scene_element(frame):
        return None
    try:
        element = wmi.get_element(frame)
    except WmException:  # an unknown id
        return None
    if element is None or (_first(element, "skiros:FrameId") or element.id) != frame:
        return None
    return element


def _frame_to_root(wmi, frame, moving_id, max_depth=32):
    """(pose of ``frame`` in the root frame, root frame name), walking BaseFrameIds through the world model."""
    t = geo.IDENTITY
    seen = []
    while len(seen) < max_depth:
        element = _frame_element(wmi, frame)
        if element is None:
            return t, frame
        if element.id == moving_id:
            raise ValueError(f"Frame {frame} belongs to the object being moved")
        pose = geo.element_pose(element)
        if pose is None:
            raise ValueError(f"{element.id} (frame {frame}) has no pose in the world model")
        seen.append(frame)
        t = geo.compose(pose, t)
        parent = _first(element, "skiros:BaseFrameId")
        if not parent:
            raise ValueError(f"{element.id} (frame {frame}) has a pose but no skiros:BaseFrameId")
        if parent in seen:
            raise ValueError(f"Frame loop in the world model: {seen + [parent]}")
        frame = parent
    raise ValueError(f"Frame chain longer than {max_depth} from {seen[0]}: {seen}")
