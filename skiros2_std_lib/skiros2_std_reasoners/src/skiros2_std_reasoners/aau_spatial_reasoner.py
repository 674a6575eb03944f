"""AauSpatialReasoner: element poses as tf frames, elements that follow tf frames, spatial relations.

Loaded by the world model server from ``~reasoners_pkgs`` (and, for ``Element.getData``, in every
process that handles elements). Reference: SkiROS2 spec §4.7; README of this package.

Server side (``init(store)`` + ``execute()``):

- ``parse`` (called by the store on add/update/remove) keeps a registry of the elements tagged with
  this reasoner. Each published element has a pre-built ``TransformStamped`` that changes only when
  its pose changes.
- ``run`` (25 Hz) retries pending rebases, integrates velocities, follows linked frames (tf lookups
  at ``Time(0)``, never blocking) and broadcasts every registered frame in ONE ``TFMessage``.
  Pose changes it makes are written back through the store's ``update_properties``, so
  ``/wm/monitor`` publishes an "update".

Client side: data codes (``getData``/``setData``), ``computeRelations``, ``get_transform`` and
``transform``; a tf listener is created only when a lookup needs one.
"""

import copy
import math
import threading
import time

import skiros2_common.tools.logger as log
from skiros2_common.core import geometry as geo
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.core.utils import with_prefix
from skiros2_common.core.vocabulary import (
    BASE_FRAME_ID,
    CONTAIN,
    FRAME_ID,
    HAS_A,
    LINKED_TO_FRAME_ID,
    ORIENTATION_KEYS,
    POSITION_KEYS,
    PUBLISH_TF,
    PUSH_TO_FRAME_ID,
    SCENE_ROOT,
    SIZE_KEYS,
    SPATIALLY_RELATED,
    TF_TIME_STAMP,
    VELOCITY_KEYS,
)
from skiros2_std_reasoners import data_codes
from skiros2_std_reasoners import spatial_relations as sr
from skiros2_std_reasoners.data_codes import DATA_CODES, set_floats, text
from skiros2_std_reasoners.frames import FramePublisher

_TAG = "AauSpatialReasoner"
DEFAULT_SCENE_FRAME = "map"
_DEFAULT_SPATIAL_PREDICATES = (SPATIALLY_RELATED, CONTAIN, HAS_A)

OWNED_PROPERTIES = POSITION_KEYS + ORIENTATION_KEYS + SIZE_KEYS + (
    BASE_FRAME_ID, FRAME_ID, TF_TIME_STAMP, PUBLISH_TF, LINKED_TO_FRAME_ID, PUSH_TO_FRAME_ID) + VELOCITY_KEYS

_FLOAT_DEFAULTS = POSITION_KEYS + ORIENTATION_KEYS + SIZE_KEYS + (TF_TIME_STAMP,)
_STRING_DEFAULTS = (BASE_FRAME_ID, FRAME_ID)


def _flag(element, key, default=False):
    prop = element._properties.get(key)
    value = prop.value if prop is not None else None
    if value is None:
        return default
    if isinstance(value, str):
        return value.strip().lower() in ("true", "1", "yes", "on")
    return bool(value)


def _set_pose(element, pose):
    set_floats(element, POSITION_KEYS, pose[0])
    set_floats(element, ORIENTATION_KEYS, pose[1])


class AauSpatialReasoner(DiscreteReasoner):
    """The spatial reasoner of SkiROS2 (tf2-based): see the module docstring and the package README."""

    RATE = 25.0
    """Publishing and following rate (Hz)."""
    POSITION_TOLERANCE = 1e-6
    """A linked frame that moved less than this (m per coordinate) is not written back."""
    ORIENTATION_TOLERANCE = 1e-5
    """... nor one that turned less than this (per quaternion component)."""
    FIRST_LOOKUP_TIMEOUT = 0.5
    """The first tf lookup of a client process (with a fresh listener) waits up to this long (s)."""

    def __init__(self, tf=None):
        """Args: tf: a tf backend (``publish``, ``lookup``, ``now``, ``close``); default: ``RosTf`` at ``init``."""
        super().__init__()
        self._lock = threading.RLock()
        self._store = None
        self._tf = tf
        self._tf_fresh = False
        self._elements = {}        # id -> copy of the tagged element as last parsed
        self._parents = {}         # id -> id of its spatial parent (every parsed element)
        self._frames = FramePublisher(lambda: self._tf)
        self._linked = {}          # ids with LinkedToFrameId (insertion-ordered set)
        self._moving = {}          # ids with a non-zero velocity (insertion-ordered set)
        self._to_rebase = {}       # id -> parent frame its pose must be expressed in
        self._scene_frame = DEFAULT_SCENE_FRAME
        self._spatial_predicates = None
        self._last_cycle = None
        self._warned = set()

    # ==============================================================================================
    # life cycle (server)
    # ==============================================================================================
    def init(self, wmi, tf=None):
        """Called by the world model server with its scene store.

        Args:
            wmi: the store: ``get_element(id)``, ``update_properties(e, author, reasoner)``,
                ``get_recursive(id, rel_filter, type_filter)``, ``get_sub_properties(p)`` are used when present.
            tf: a tf backend (``publish``, ``lookup``, ``now``, ``close``); default a ``RosTf`` made here.
        """
        super().init(wmi)
        self._store = wmi
        self._spatial_predicates = None
        add_listener = getattr(wmi, "add_listener", None)
        if add_listener is not None:
            add_listener(self._on_store_change)
        if tf is not None:
            self._tf = tf
        elif self._tf is None:
            from skiros2_std_reasoners.tf_backend import RosTf
            self._tf = RosTf(skip_own=True)
        self._tf_fresh = False

    def _on_store_change(self, action, elements, relation, author):
        """Store listener: a reset or a scene load replaced the scene without parse calls."""
        if action == "reset":
            self.resync()

    def run(self):
        """Retry rebases, integrate velocities, follow linked frames and publish, at ``RATE`` Hz."""
        self.resync()
        period = 1.0 / self.RATE
        rate = None
        try:
            import rospy
            if rospy.core.is_initialized():
                rate = rospy.Rate(self.RATE)
        except ImportError:
            rate = None
        while not self.stopRequested:
            try:
                self.cycle()
            except Exception as e:  # noqa: BLE001 - the loop must survive a bad element
                self._warn_once(f"cycle:{type(e).__name__}", f"Publishing cycle failed: {type(e).__name__}: {e}")
            if rate is not None:
                try:
                    rate.sleep()
                except Exception:  # noqa: BLE001 - ROS shut down or time moved backwards
                    import rospy
                    if rospy.is_shutdown():
                        return
            else:
                time.sleep(period)

    def cycle(self, dt=None):
        """One iteration of the loop: rebases, velocities, linked frames, then one tf message."""
        now_mono = time.monotonic()
        if dt is None:
            dt = 0.0 if self._last_cycle is None else now_mono - self._last_cycle
        self._last_cycle = now_mono
        writes = {}
        with self._lock:
            if self._to_rebase:
                self._retry_rebases(writes)
            if self._moving and dt > 0:
                self._integrate_velocities(dt, writes)
            if self._linked:
                self._follow_linked(writes)
            self._frames.publish()
        if writes:
            self._write_back(list(writes.values()))

    def resync(self):
        """Rebuilds the registry from the store's scene tree (after a start or a scene load)."""
        store = self._store
        if store is None or not hasattr(store, "get_recursive"):
            return
        try:
            tree = store.get_recursive(SCENE_ROOT, "skiros:sceneProperty", "")
        except Exception as e:  # noqa: BLE001 - no scene yet: nothing to publish
            log.debug(_TAG, f"resync: no scene ({e})")
            return
        elements = list(tree.values()) if isinstance(tree, dict) else list(tree)
        with self._lock:
            self._clear()
            for e in elements:
                if e.id == SCENE_ROOT:
                    self._scene_frame = text(e, FRAME_ID) or DEFAULT_SCENE_FRAME
                self._record_parents(e)
            for e in elements:
                if e.id != SCENE_ROOT and self._is_tagged(e):
                    self._track(copy.deepcopy(e), write=False)

    def _clear(self):
        self._elements.clear()
        self._parents.clear()
        self._frames.clear()
        self._linked.clear()
        self._moving.clear()
        self._to_rebase.clear()

    # ==============================================================================================
    # parse (called by the store on every add / update / remove)
    # ==============================================================================================
    def parse(self, element, action):
        """Completes an element before the store writes it: frames, spatial parent, rebase; tracks it."""
        with self._lock:
            if element.id == SCENE_ROOT:
                if action in ("add", "update"):
                    if not text(element, FRAME_ID):
                        element.setProperty(FRAME_ID, DEFAULT_SCENE_FRAME, "xsd:string")
                    self._scene_frame = text(element, FRAME_ID)
                return True
            if action == "remove":
                self._untrack(element.id)
                self._parents.pop(element.id, None)
                return True
            if action not in ("add", "update"):
                return True
            self._record_parents(element)
            if not self._is_tagged(element):
                if element.id not in self._elements:
                    return True
                if action == "add" or element.hasProperty("skiros:DiscreteReasoner"):
                    self._untrack(element.id)       # the reasoner was detached
                    return True
                # a partial update_properties without the tag: the stored element keeps it
                element.setProperty("skiros:DiscreteReasoner", self.__class__.__name__)
            self._complete(element)
            self._track(copy.deepcopy(element), write=True)
            return True

    def _is_tagged(self, element):
        return element.hasProperty("skiros:DiscreteReasoner", self.__class__.__name__)

    def _spatial_preds(self):
        if self._spatial_predicates is None:
            preds = None
            store = self._store
            candidates = [getattr(store, n, None) for n in ("get_sub_properties", "sub_properties")]
            onto = getattr(store, "_onto", None) or getattr(store, "ontology", None)
            candidates.append(getattr(onto, "sub_properties", None))
            for fn in candidates:
                if fn is None:
                    continue
                try:
                    preds = {str(p) for p in fn(SPATIALLY_RELATED)}
                    break
                except Exception:  # noqa: BLE001 - fall back to the base ontology's list
                    preds = None
            self._spatial_predicates = frozenset(preds or ()) | frozenset(_DEFAULT_SPATIAL_PREDICATES)
        return self._spatial_predicates

    def _record_parents(self, element):
        """Remembers the element's spatial parent (incoming relation) and children (outgoing ones)."""
        preds = self._spatial_preds()
        eid = element.id
        if not eid:
            return
        for r in element._relations:
            if with_prefix(r["type"]) not in preds or not r.get("state", True):
                continue
            src, dst = r["src"], r["dst"]
            if not isinstance(src, str) or not isinstance(dst, str):
                continue
            if dst in ("-1", eid) and src not in ("-1", eid):
                self._parents[eid] = src
            elif src in ("-1", eid) and dst not in ("-1", eid):
                self._parents[dst] = eid

    def _spatial_parent(self, element):
        preds = self._spatial_preds()
        for r in element._relations:
            if with_prefix(r["type"]) in preds and r.get("state", True) and r["dst"] in ("-1", element.id) \
                    and isinstance(r["src"], str) and r["src"] not in ("-1", element.id):
                return r["src"]
        return self._parents.get(element.id)

    def _parent_frame(self, element, fetch=True):
        """The frame of the nearest published or linked ancestor, else the scene's frame.

        ``fetch``: ancestors the registry does not know are read from the store. The loop thread passes
        False: it holds the reasoner's lock, and the store calls ``parse`` holding its own.
        """
        visited = {element.id}
        parent = self._spatial_parent(element)
        while parent and parent not in visited:
            if parent == SCENE_ROOT:
                return self._scene_frame
            visited.add(parent)
            e = self._elements.get(parent)
            if e is None and fetch:
                e = self._fetch(parent)
            if e is not None and self._is_tagged(e):
                linked = text(e, LINKED_TO_FRAME_ID)
                if linked:
                    return linked
                if parent in self._frames or (_flag(e, PUBLISH_TF) and geo.element_pose(e) is not None):
                    return parent
            parent = self._parents.get(parent)
            if parent is None and e is not None:
                parent = self._spatial_parent(e)
        return self._scene_frame

    def _fetch(self, eid):
        """An element the registry does not know, from the store (None if unknown)."""
        store = self._store
        if store is None or not hasattr(store, "get_element"):
            return None
        try:
            e = store.get_element(eid)
        except Exception:  # noqa: BLE001 - unknown id: no ancestor there
            return None
        if e is not None:
            self._record_parents(e)
        return e

    def _complete(self, element):
        """FrameId, a spatial parent, BaseFrameId and (if needed) the pose rebased into the parent frame."""
        if element.id:
            element.setProperty(FRAME_ID, element.id, "xsd:string")
        publish = _flag(element, PUBLISH_TF, False)
        if publish and self._spatial_parent(element) is None:
            element.addRelation(SCENE_ROOT, "skiros:contain", "-1")
            self._parents[element.id] = SCENE_ROOT
        self._to_rebase.pop(element.id, None)
        parent_frame = self._parent_frame(element)
        base = text(element, BASE_FRAME_ID)
        pose = geo.element_pose(element)
        if pose is not None and not sr.is_finite(geo.element_values(element, ORIENTATION_KEYS)):
            set_floats(element, ORIENTATION_KEYS, pose[1])      # a position without orientation: identity
        if not base:
            if publish or text(element, LINKED_TO_FRAME_ID) or pose is not None:
                element.setProperty(BASE_FRAME_ID, parent_frame, "xsd:string")
        elif base != parent_frame and (publish or text(element, LINKED_TO_FRAME_ID)):
            if pose is None or text(element, LINKED_TO_FRAME_ID):
                element.setProperty(BASE_FRAME_ID, parent_frame, "xsd:string")
            else:
                moved = self._rebase_pose(pose, base, parent_frame)
                if moved is None:
                    self._to_rebase[element.id] = parent_frame
                else:
                    _set_pose(element, moved)
                    element.setProperty(BASE_FRAME_ID, parent_frame, "xsd:string")

    def _rebase_pose(self, pose, base, target):
        """``pose`` (in ``base``) expressed in ``target``, or None if the frames are not connected yet."""
        t = self._pose_between(target, base)
        if t is None:
            return None
        return sr.compose(t, pose)

    # ==============================================================================================
    # registry
    # ==============================================================================================
    def _track(self, element, write):
        """Registers a (copied) tagged element: published frame, linked, moving."""
        eid = element.id
        if not eid:
            return
        self._elements[eid] = element
        if text(element, LINKED_TO_FRAME_ID):
            self._linked[eid] = None
        else:
            self._linked.pop(eid, None)
        velocity = geo.element_values(element, VELOCITY_KEYS)
        if any(v for v in velocity if isinstance(v, (int, float)) and math.isfinite(v)):
            self._moving[eid] = None
        else:
            self._moving.pop(eid, None)
        if not write and eid not in self._to_rebase:
            base = text(element, BASE_FRAME_ID)
            parent_frame = self._parent_frame(element, fetch=False)
            if base and base != parent_frame and _flag(element, PUBLISH_TF) and not text(element, LINKED_TO_FRAME_ID):
                self._to_rebase[eid] = parent_frame
        self._update_frame(element)

    def _untrack(self, eid):
        self._elements.pop(eid, None)
        self._linked.pop(eid, None)
        self._moving.pop(eid, None)
        self._to_rebase.pop(eid, None)
        self._frames.drop(eid)

    def _update_frame(self, element):
        """Creates or updates the element's published frame (or drops it when it is not published)."""
        pose = geo.element_pose(element)
        base = text(element, BASE_FRAME_ID)
        if not (_flag(element, PUBLISH_TF) and pose is not None and base):
            self._frames.drop(element.id)
            return
        self._frames.update(element.id, pose, base, text(element, PUSH_TO_FRAME_ID))

    # ==============================================================================================
    # the loop's work
    # ==============================================================================================
    def _retry_rebases(self, writes):
        for eid, parent_frame in list(self._to_rebase.items()):
            e = self._elements.get(eid)
            if e is None:
                self._to_rebase.pop(eid, None)
                continue
            pose = geo.element_pose(e)
            base = text(e, BASE_FRAME_ID)
            if pose is None or not base or base == parent_frame:
                self._to_rebase.pop(eid, None)
                continue
            moved = self._rebase_pose(pose, base, parent_frame)
            if moved is None:
                continue
            self._to_rebase.pop(eid, None)
            _set_pose(e, moved)
            e.setProperty(BASE_FRAME_ID, parent_frame, "xsd:string")
            self._update_frame(e)
            writes[eid] = e

    def _integrate_velocities(self, dt, writes):
        for eid in list(self._moving):
            e = self._elements.get(eid)
            pose = geo.element_pose(e) if e is not None else None
            if pose is None:
                continue
            v = [float(x) if isinstance(x, (int, float)) and math.isfinite(x) else 0.0
                 for x in geo.element_values(e, VELOCITY_KEYS)]
            p = tuple(pose[0][i] + v[i] * dt for i in range(3))
            set_floats(e, POSITION_KEYS, p)
            self._update_frame(e)
            writes[eid] = e

    def _follow_linked(self, writes):
        for eid in list(self._linked):
            e = self._elements.get(eid)
            if e is None:
                continue
            linked = text(e, LINKED_TO_FRAME_ID)
            base = text(e, BASE_FRAME_ID) or self._parent_frame(e, fetch=False)
            if not linked or linked == base:
                continue
            pose = self._pose_between(base, linked)
            if pose is None:
                self._warn_once(f"linked:{eid}", f"{eid}: no tf from {base} to {linked} yet")
                continue
            current = geo.element_pose(e)
            if current is not None and text(e, BASE_FRAME_ID) == base and sr.poses_close(
                    current, pose, self.POSITION_TOLERANCE, self.ORIENTATION_TOLERANCE):
                continue
            _set_pose(e, pose)
            e.setProperty(BASE_FRAME_ID, base, "xsd:string")
            if self._tf is not None:
                try:
                    e.setProperty(TF_TIME_STAMP, self._tf.now().to_sec(), "xsd:double")
                except AttributeError:
                    pass
            self._update_frame(e)
            writes[eid] = e

    def _write_back(self, elements):
        """Writes the reasoner's properties of changed elements to the store, which publishes the update.

        One ``update_properties_many`` call for the cycle when the store has it (one monitor message);
        element by element when it fails (an element was removed meanwhile) or the store has no batch call.
        """
        store = self._store
        if store is None:
            return
        name = self.__class__.__name__
        copies = [copy.deepcopy(e) for e in elements]
        many = getattr(store, "update_properties_many", None)
        if many is not None and len(copies) > 1:
            try:
                many(copies, name, name)
                return
            except Exception as ex:  # noqa: BLE001 - all or none: retry one by one
                log.debug(_TAG, f"batched write back failed ({ex}); writing element by element")
                copies = [copy.deepcopy(e) for e in elements]
        update = getattr(store, "update_properties", None)
        if update is None:
            return
        for e in copies:
            try:
                update(e, name, name)
            except Exception as ex:  # noqa: BLE001 - element removed meanwhile
                log.debug(_TAG, f"write back of {e.id} failed: {ex}")

    def _warn_once(self, key, text):
        if key not in self._warned:
            self._warned.add(key)
            log.warn(_TAG, text)

    # ==============================================================================================
    # transforms
    # ==============================================================================================
    def _ensure_tf(self):
        if self._tf is None:
            try:
                import rospy
                if not rospy.core.is_initialized():
                    return None
                from skiros2_std_reasoners.tf_backend import RosTf
                self._tf = RosTf(skip_own=False)
                self._tf_fresh = True
            except Exception as e:  # noqa: BLE001 - no ROS here: local lookups only
                self._warn_once("tf", f"No tf available: {e}")
                return None
        return self._tf

    def _pose_between(self, base, target, timeout=0.0):
        """The pose of frame ``target`` in frame ``base`` (our frames locally, the rest through tf), or None."""
        if base == target:
            return ((0.0, 0.0, 0.0), sr.IDENTITY_Q)
        rb, tb = self._frames.root_pose(base)
        rt, tt = self._frames.root_pose(target)
        if rb == rt:
            return sr.relative(tb, tt)
        tf = self._ensure_tf()
        if tf is None:
            return None
        if self._tf_fresh:
            timeout = max(timeout, self.FIRST_LOOKUP_TIMEOUT)
            self._tf_fresh = False
        roots = tf.lookup(rb, rt, timeout)
        if roots is None:
            return None
        return sr.compose(sr.invert(tb), sr.compose(roots, tt))

    def get_transform(self, base_frm, target_frm, duration=0.0):
        """The pose of ``target_frm`` in ``base_frm``: ``((x, y, z), (qx, qy, qz, qw))`` or ``(None, None)``.

        Args:
            duration: seconds (or a rospy.Duration) to wait for tf; 0 answers from what is known now.
        """
        timeout = duration.to_sec() if hasattr(duration, "to_sec") else float(duration or 0.0)
        with self._lock:
            pose = self._pose_between(base_frm, target_frm, timeout)
        if pose is None:
            return None, None
        return pose

    def transform(self, element, target_frame, duration=0.0):
        """Re-expresses the element's pose in ``target_frame`` (and sets BaseFrameId). True on success."""
        pose = geo.element_pose(element)
        base = text(element, BASE_FRAME_ID)
        if pose is None or not base:
            log.error(_TAG, f"transform: {element.printState()} has no pose or BaseFrameId")
            return False
        t = self.get_transform(target_frame, base, duration)
        if t[0] is None:
            log.error(_TAG, f"transform: no tf from {base} to {target_frame}")
            return False
        _set_pose(element, sr.compose(t, pose))
        element.setProperty(BASE_FRAME_ID, target_frame, "xsd:string")
        return True

    # ==============================================================================================
    # properties and data codes
    # ==============================================================================================
    def onAddProperties(self, element):
        """Typed empty pose, size and frame properties; PublishTf True unless set."""
        for key in _FLOAT_DEFAULTS:
            if not element.hasProperty(key):
                element.setProperty(key, None, "xsd:double")
        for key in _STRING_DEFAULTS:
            if not element.hasProperty(key):
                element.setProperty(key, None, "xsd:string")
        if not element.hasProperty(PUBLISH_TF, not_none=True):
            element.setProperty(PUBLISH_TF, True, "xsd:boolean")

    def onRemoveProperties(self, element):
        for key in _FLOAT_DEFAULTS + _STRING_DEFAULTS + (PUBLISH_TF,):
            element.removeProperty(key)

    def getAssociatedData(self):
        return list(DATA_CODES)

    def getAssociatedProperties(self):
        return list(OWNED_PROPERTIES)

    def getAssociatedRelations(self):
        return list(sr.SPATIAL_RELATIONS)

    def hasData(self, element, get_code):
        return data_codes.has_data(element, get_code)

    def getData(self, element, get_code):
        """See :func:`skiros2_std_reasoners.data_codes.get_data`."""
        return data_codes.get_data(element, get_code)

    def setData(self, element, data, set_code):
        """See :func:`skiros2_std_reasoners.data_codes.set_data`."""
        data_codes.set_data(element, data, set_code)

    # ==============================================================================================
    # relations
    # ==============================================================================================
    def _relative_pose(self, sub, obj):
        """The object's pose in the subject's frame, or None."""
        ps, po = geo.element_pose(sub), geo.element_pose(obj)
        if ps is None or po is None:
            return None
        bs, bo = text(sub, BASE_FRAME_ID), text(obj, BASE_FRAME_ID)
        fs = text(sub, FRAME_ID) or sub.id
        fo = text(obj, FRAME_ID) or obj.id
        if bs == bo:
            return sr.relative(ps, po)
        if fs and bo == fs:
            return po
        if fo and bs == fo:
            return sr.invert(ps)
        with self._lock:
            t = self._pose_between(bs, bo)
        if t is None:
            return None
        return sr.relative(ps, sr.compose(t, po))

    def computeRelations(self, sub, obj, with_metrics=False):
        """The spatial relations "sub R obj": one Allen relation per axis and one orientation relation.

        The object's pose is expressed in the subject's frame (through tf when their base frames
        differ); the subject's box is centred at its origin. Returns e.g. ``[':pX', ':pY', ':fZ', ':pA']``
        (with_metrics: ``[[relation, metric], ...]``), or ``[':unknownT']`` without poses or transform.
        """
        rel = self._relative_pose(sub, obj)
        if rel is None:
            return [[sr.UNKNOWN, None]] if with_metrics else [sr.UNKNOWN]
        return sr.box_relations(sr.size_or_zero(geo.element_values(sub, SIZE_KEYS)), rel[0], sr.size_or_zero(geo.element_values(obj, SIZE_KEYS)),
                                rel[1], with_metrics)


__all__ = ["AauSpatialReasoner", "DATA_CODES", "OWNED_PROPERTIES"]
