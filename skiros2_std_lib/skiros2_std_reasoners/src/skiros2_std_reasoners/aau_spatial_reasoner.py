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
from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_std_reasoners import spatial_relations as sr

_TAG = "AauSpatialReasoner"
SCENE_ID = "skiros:Scene-0"
DEFAULT_SCENE_FRAME = "map"
SPATIALLY_RELATED = "skiros:spatiallyRelated"
_DEFAULT_SPATIAL_PREDICATES = ("skiros:spatiallyRelated", "skiros:contain", "skiros:hasA")

POSITION = ("skiros:PositionX", "skiros:PositionY", "skiros:PositionZ")
ORIENTATION = ("skiros:OrientationX", "skiros:OrientationY", "skiros:OrientationZ", "skiros:OrientationW")
SIZE = ("skiros:SizeX", "skiros:SizeY", "skiros:SizeZ")
VELOCITY = ("skiros:VelocityX", "skiros:VelocityY", "skiros:VelocityZ")
BASE_FRAME = "skiros:BaseFrameId"
FRAME = "skiros:FrameId"
STAMP = "skiros:TfTimeStamp"
PUBLISH = "skiros:PublishTf"
LINKED = "skiros:LinkedToFrameId"
PUSH = "skiros:PushToFrameId"

DATA_CODES = (":Position", ":Orientation", ":OrientationEuler", ":Pose", ":Size",
              ":PoseMsg", ":PoseStampedMsg", ":TransformMsg")
OWNED_PROPERTIES = POSITION + ORIENTATION + SIZE + (BASE_FRAME, FRAME, STAMP, PUBLISH, LINKED, PUSH) + VELOCITY

_FLOAT_DEFAULTS = POSITION + ORIENTATION + SIZE + (STAMP,)
_STRING_DEFAULTS = (BASE_FRAME, FRAME)


# --- small element helpers -------------------------------------------------------------------------

def _values(element, keys):
    out = []
    for key in keys:
        prop = element._properties.get(key)
        out.append(prop.value if prop is not None else None)
    return out


def _string(element, key):
    prop = element._properties.get(key)
    value = prop.value if prop is not None else None
    return value if isinstance(value, str) and value else ""


def _flag(element, key, default=False):
    prop = element._properties.get(key)
    value = prop.value if prop is not None else None
    if value is None:
        return default
    if isinstance(value, str):
        return value.strip().lower() in ("true", "1", "yes", "on")
    return bool(value)


def _set_floats(element, keys, values):
    values = list(values)
    if len(values) != len(keys):
        log.error(_TAG, f"{element.printState()}: {len(keys)} values expected for {', '.join(keys)}, got {values!r}. "
                        "Ignored.")
        return
    for key, value in zip(keys, values, strict=True):
        element.setProperty(key, None if value is None else float(value), "xsd:double")


def _element_pose(element):
    """((x, y, z), (qx, qy, qz, qw)) of the element, orientation identity if missing; None without position."""
    p = _values(element, POSITION)
    if not sr.is_finite(p):
        return None
    q = _values(element, ORIENTATION)
    if not sr.is_finite(q):
        q = sr.IDENTITY_Q
    try:
        q = sr.q_normalize(q)
    except ValueError:
        return None
    return (tuple(float(v) for v in p), q)


def _canon_pred(pred):
    """``:contain`` and ``contain`` as the store writes them: ``skiros:contain`` (the default prefix)."""
    if not isinstance(pred, str):
        return pred
    if pred.startswith(":"):
        return "skiros" + pred
    return pred if ":" in pred else "skiros:" + pred


def _set_pose(element, pose):
    _set_floats(element, POSITION, pose[0])
    _set_floats(element, ORIENTATION, pose[1])


class _Frame:
    """A published frame: its pre-built TransformStamped and, if PushToFrameId is set, its alias."""

    __slots__ = ("msg", "push")

    def __init__(self, msg, push=None):
        self.msg = msg
        self.push = push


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
        self._frames = {}          # id -> _Frame (published)
        self._chain = {}           # frame id -> (base frame id, pose): our own frames, for local lookups
        self._linked = {}          # ids with LinkedToFrameId (insertion-ordered set)
        self._moving = {}          # ids with a non-zero velocity (insertion-ordered set)
        self._to_rebase = {}       # id -> parent frame its pose must be expressed in
        self._batch = []
        self._batch_dirty = False
        self._last_stamp = None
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
            self._publish()
        if writes:
            self._write_back(list(writes.values()))

    def resync(self):
        """Rebuilds the registry from the store's scene tree (after a start or a scene load)."""
        store = self._store
        if store is None or not hasattr(store, "get_recursive"):
            return
        try:
            tree = store.get_recursive(SCENE_ID, "skiros:sceneProperty", "")
        except Exception as e:  # noqa: BLE001 - no scene yet: nothing to publish
            log.debug(_TAG, f"resync: no scene ({e})")
            return
        elements = list(tree.values()) if isinstance(tree, dict) else list(tree)
        with self._lock:
            self._clear()
            for e in elements:
                if e.id == SCENE_ID:
                    self._scene_frame = _string(e, FRAME) or DEFAULT_SCENE_FRAME
                self._record_parents(e)
            for e in elements:
                if e.id != SCENE_ID and self._is_tagged(e):
                    self._track(copy.deepcopy(e), write=False)

    def _clear(self):
        self._elements.clear()
        self._parents.clear()
        self._frames.clear()
        self._chain.clear()
        self._linked.clear()
        self._moving.clear()
        self._to_rebase.clear()
        self._batch = []
        self._batch_dirty = True

    # ==============================================================================================
    # parse (called by the store on every add / update / remove)
    # ==============================================================================================
    def parse(self, element, action):
        """Completes an element before the store writes it: frames, spatial parent, rebase; tracks it."""
        with self._lock:
            if element.id == SCENE_ID:
                if action in ("add", "update"):
                    if not _string(element, FRAME):
                        element.setProperty(FRAME, DEFAULT_SCENE_FRAME, "xsd:string")
                    self._scene_frame = _string(element, FRAME)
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
            if _canon_pred(r["type"]) not in preds or not r.get("state", True):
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
            if _canon_pred(r["type"]) in preds and r.get("state", True) and r["dst"] in ("-1", element.id) \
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
            if parent == SCENE_ID:
                return self._scene_frame
            visited.add(parent)
            e = self._elements.get(parent)
            if e is None and fetch:
                e = self._fetch(parent)
            if e is not None and self._is_tagged(e):
                linked = _string(e, LINKED)
                if linked:
                    return linked
                if parent in self._frames or (_flag(e, PUBLISH) and _element_pose(e) is not None):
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
            element.setProperty(FRAME, element.id, "xsd:string")
        publish = _flag(element, PUBLISH, False)
        if publish and self._spatial_parent(element) is None:
            element.addRelation(SCENE_ID, "skiros:contain", "-1")
            self._parents[element.id] = SCENE_ID
        self._to_rebase.pop(element.id, None)
        parent_frame = self._parent_frame(element)
        base = _string(element, BASE_FRAME)
        pose = _element_pose(element)
        if pose is not None and not sr.is_finite(_values(element, ORIENTATION)):
            _set_floats(element, ORIENTATION, pose[1])      # a position without orientation: identity
        if not base:
            if publish or _string(element, LINKED) or pose is not None:
                element.setProperty(BASE_FRAME, parent_frame, "xsd:string")
        elif base != parent_frame and (publish or _string(element, LINKED)):
            if pose is None or _string(element, LINKED):
                element.setProperty(BASE_FRAME, parent_frame, "xsd:string")
            else:
                moved = self._rebase_pose(pose, base, parent_frame)
                if moved is None:
                    self._to_rebase[element.id] = parent_frame
                else:
                    _set_pose(element, moved)
                    element.setProperty(BASE_FRAME, parent_frame, "xsd:string")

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
        if _string(element, LINKED):
            self._linked[eid] = None
        else:
            self._linked.pop(eid, None)
        velocity = _values(element, VELOCITY)
        if any(v for v in velocity if isinstance(v, (int, float)) and math.isfinite(v)):
            self._moving[eid] = None
        else:
            self._moving.pop(eid, None)
        if not write and eid not in self._to_rebase:
            base = _string(element, BASE_FRAME)
            parent_frame = self._parent_frame(element, fetch=False)
            if base and base != parent_frame and _flag(element, PUBLISH) and not _string(element, LINKED):
                self._to_rebase[eid] = parent_frame
        self._update_frame(element)

    def _untrack(self, eid):
        self._elements.pop(eid, None)
        self._linked.pop(eid, None)
        self._moving.pop(eid, None)
        self._to_rebase.pop(eid, None)
        self._drop_frame(eid)

    def _drop_frame(self, eid):
        frame = self._frames.pop(eid, None)
        if frame is not None:
            self._chain.pop(frame.msg.child_frame_id, None)
            if frame.push is not None:
                self._chain.pop(frame.push.child_frame_id, None)
            self._batch_dirty = True

    def _update_frame(self, element):
        """Creates or updates the element's pre-built transform (or drops it when it is not published)."""
        eid = element.id
        pose = _element_pose(element)
        base = _string(element, BASE_FRAME)
        if not (_flag(element, PUBLISH) and pose is not None and base):
            self._drop_frame(eid)
            return
        frame = self._frames.get(eid)
        push_id = _string(element, PUSH)
        if frame is None:
            frame = _Frame(self._make_transform(base, eid))
            self._frames[eid] = frame
            self._batch_dirty = True
        elif frame.msg.header.frame_id != base:
            self._chain.pop(frame.msg.child_frame_id, None)
            frame.msg.header.frame_id = base
        if push_id:
            if frame.push is None:
                frame.push = self._make_transform(base, push_id)
                self._batch_dirty = True
            elif frame.push.child_frame_id != push_id:
                self._chain.pop(frame.push.child_frame_id, None)
                frame.push.child_frame_id = push_id
            frame.push.header.frame_id = base
        elif frame.push is not None:
            self._chain.pop(frame.push.child_frame_id, None)
            frame.push = None
            self._batch_dirty = True
        self._set_frame_pose(frame, pose)

    def _set_frame_pose(self, frame, pose):
        remember = getattr(self._tf, "remember", None)
        for msg in (frame.msg, frame.push):
            if msg is None:
                continue
            t, r = msg.transform.translation, msg.transform.rotation
            (t.x, t.y, t.z), (r.x, r.y, r.z, r.w) = pose
            self._chain[msg.child_frame_id] = (msg.header.frame_id, pose)
            if remember is not None:
                remember(msg)       # frames others hang below ours resolve in our own buffer too

    @staticmethod
    def _make_transform(parent, child):
        from geometry_msgs.msg import TransformStamped
        msg = TransformStamped()
        msg.header.frame_id = parent
        msg.child_frame_id = child
        msg.transform.rotation.w = 1.0
        return msg

    def _publish(self):
        tf = self._tf
        if tf is None:
            return
        if self._batch_dirty:
            batch = []
            for frame in self._frames.values():
                batch.append(frame.msg)
                if frame.push is not None:
                    batch.append(frame.push)
            self._batch = batch
            self._batch_dirty = False
        if not self._batch:
            return
        stamp = tf.now()
        if stamp == self._last_stamp:
            return          # time did not move (paused simulation): tf2 would drop repeated data
        self._last_stamp = stamp
        for msg in self._batch:
            msg.header.stamp = stamp
        tf.publish(self._batch)

    # ==============================================================================================
    # the loop's work
    # ==============================================================================================
    def _retry_rebases(self, writes):
        for eid, parent_frame in list(self._to_rebase.items()):
            e = self._elements.get(eid)
            if e is None:
                self._to_rebase.pop(eid, None)
                continue
            pose = _element_pose(e)
            base = _string(e, BASE_FRAME)
            if pose is None or not base or base == parent_frame:
                self._to_rebase.pop(eid, None)
                continue
            moved = self._rebase_pose(pose, base, parent_frame)
            if moved is None:
                continue
            self._to_rebase.pop(eid, None)
            _set_pose(e, moved)
            e.setProperty(BASE_FRAME, parent_frame, "xsd:string")
            self._update_frame(e)
            writes[eid] = e

    def _integrate_velocities(self, dt, writes):
        for eid in list(self._moving):
            e = self._elements.get(eid)
            pose = _element_pose(e) if e is not None else None
            if pose is None:
                continue
            v = [float(x) if isinstance(x, (int, float)) and math.isfinite(x) else 0.0
                 for x in _values(e, VELOCITY)]
            p = tuple(pose[0][i] + v[i] * dt for i in range(3))
            _set_floats(e, POSITION, p)
            self._update_frame(e)
            writes[eid] = e

    def _follow_linked(self, writes):
        for eid in list(self._linked):
            e = self._elements.get(eid)
            if e is None:
                continue
            linked = _string(e, LINKED)
            base = _string(e, BASE_FRAME) or self._parent_frame(e, fetch=False)
            if not linked or linked == base:
                continue
            pose = self._pose_between(base, linked)
            if pose is None:
                self._warn_once(f"linked:{eid}", f"{eid}: no tf from {base} to {linked} yet")
                continue
            current = _element_pose(e)
            if current is not None and _string(e, BASE_FRAME) == base and sr.poses_close(
                    current, pose, self.POSITION_TOLERANCE, self.ORIENTATION_TOLERANCE):
                continue
            _set_pose(e, pose)
            e.setProperty(BASE_FRAME, base, "xsd:string")
            if self._tf is not None:
                try:
                    e.setProperty(STAMP, self._tf.now().to_sec(), "xsd:double")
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
    def _root_pose(self, frame):
        """(root, pose of ``frame`` in root) following our own frames up to one we do not publish."""
        pose = ((0.0, 0.0, 0.0), sr.IDENTITY_Q)
        seen = set()
        while frame in self._chain and frame not in seen:
            seen.add(frame)
            base, p = self._chain[frame]
            pose = sr.compose(p, pose)
            frame = base
        return frame, pose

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
        rb, tb = self._root_pose(base)
        rt, tt = self._root_pose(target)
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
        pose = _element_pose(element)
        base = _string(element, BASE_FRAME)
        if pose is None or not base:
            log.error(_TAG, f"transform: {element.printState()} has no pose or BaseFrameId")
            return False
        t = self.get_transform(target_frame, base, duration)
        if t[0] is None:
            log.error(_TAG, f"transform: no tf from {base} to {target_frame}")
            return False
        _set_pose(element, sr.compose(t, pose))
        element.setProperty(BASE_FRAME, target_frame, "xsd:string")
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
        if not element.hasProperty(PUBLISH, not_none=True):
            element.setProperty(PUBLISH, True, "xsd:boolean")

    def onRemoveProperties(self, element):
        for key in _FLOAT_DEFAULTS + _STRING_DEFAULTS + (PUBLISH,):
            element.removeProperty(key)

    def getAssociatedData(self):
        return list(DATA_CODES)

    def getAssociatedProperties(self):
        return list(OWNED_PROPERTIES)

    def getAssociatedRelations(self):
        return list(sr.SPATIAL_RELATIONS)

    def hasData(self, element, get_code):
        if get_code in (":Position",):
            keys = POSITION
        elif get_code in (":Orientation", ":OrientationEuler"):
            keys = ORIENTATION
        elif get_code in (":Pose", ":PoseMsg"):
            keys = POSITION + ORIENTATION
        elif get_code in (":PoseStampedMsg", ":TransformMsg"):
            return sr.is_finite(_values(element, POSITION + ORIENTATION)) and bool(_string(element, BASE_FRAME))
        elif get_code == ":Size":
            keys = SIZE
        else:
            log.error(_TAG, f"hasData: unknown code '{get_code}' (known: {', '.join(DATA_CODES)})")
            return False
        return sr.is_finite(_values(element, keys))

    def getData(self, element, get_code):
        """``:Position`` [x, y, z], ``:Orientation`` [x, y, z, w], ``:OrientationEuler`` [r, p, y],
        ``:Pose`` ([x, y, z], [x, y, z, w]), ``:Size`` [x, y, z] (None for missing values);
        ``:PoseMsg``, ``:PoseStampedMsg``, ``:TransformMsg`` (None without a pose)."""
        if get_code == ":Position":
            return _values(element, POSITION)
        if get_code == ":Orientation":
            return _values(element, ORIENTATION)
        if get_code == ":OrientationEuler":
            q = _values(element, ORIENTATION)
            if not sr.is_finite(q):
                return [None, None, None]
            try:
                return list(sr.euler_from_quaternion(q))
            except ValueError:
                return [None, None, None]
        if get_code == ":Pose":
            return (_values(element, POSITION), _values(element, ORIENTATION))
        if get_code == ":Size":
            return _values(element, SIZE)
        if get_code in (":PoseMsg", ":PoseStampedMsg", ":TransformMsg"):
            return self._make_msg(element, get_code)
        log.error(_TAG, f"getData: unknown code '{get_code}' (known: {', '.join(DATA_CODES)})")
        return None

    def _make_msg(self, element, code):
        from geometry_msgs.msg import Pose, PoseStamped, TransformStamped
        p = _values(element, POSITION)
        q = _values(element, ORIENTATION)
        if not sr.is_finite(p):
            return None
        if not sr.is_finite(q):
            q = sr.IDENTITY_Q
        if code == ":TransformMsg":
            msg = TransformStamped()
            header = msg.header
            msg.child_frame_id = _string(element, FRAME) or element.id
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
            header.frame_id = _string(element, BASE_FRAME)
            stamp = _values(element, (STAMP,))[0]
            if isinstance(stamp, (int, float)) and math.isfinite(stamp) and stamp > 0:
                import genpy
                header.stamp = genpy.Time.from_sec(float(stamp))
        return msg

    def setData(self, element, data, set_code):
        """Sets the backing properties from a data code's value (see ``getData``)."""
        if set_code == ":Position":
            _set_floats(element, POSITION, data)
        elif set_code == ":Orientation":
            _set_floats(element, ORIENTATION, data)
        elif set_code == ":OrientationEuler":
            _set_floats(element, ORIENTATION, sr.quaternion_from_euler(*data))
        elif set_code == ":Pose":
            _set_floats(element, POSITION, data[0])
            _set_floats(element, ORIENTATION, data[1])
        elif set_code == ":Size":
            _set_floats(element, SIZE, data)
        elif set_code in (":PoseMsg", ":PoseStampedMsg"):
            pose = data.pose if set_code == ":PoseStampedMsg" else data
            _set_floats(element, POSITION, (pose.position.x, pose.position.y, pose.position.z))
            o = pose.orientation
            _set_floats(element, ORIENTATION, (o.x, o.y, o.z, o.w))
            if set_code == ":PoseStampedMsg":
                self._set_header(element, data.header)
        elif set_code == ":TransformMsg":
            t, r = data.transform.translation, data.transform.rotation
            _set_floats(element, POSITION, (t.x, t.y, t.z))
            _set_floats(element, ORIENTATION, (r.x, r.y, r.z, r.w))
            self._set_header(element, data.header)
        else:
            log.error(_TAG, f"setData: unknown code '{set_code}' (known: {', '.join(DATA_CODES)})")

    @staticmethod
    def _set_header(element, header):
        if header.frame_id:
            element.setProperty(BASE_FRAME, header.frame_id, "xsd:string")
        stamp = header.stamp.to_sec()
        element.setProperty(STAMP, stamp if stamp > 0 else None, "xsd:double")

    # ==============================================================================================
    # relations
    # ==============================================================================================
    def _relative_pose(self, sub, obj):
        """The object's pose in the subject's frame, or None."""
        ps, po = _element_pose(sub), _element_pose(obj)
        if ps is None or po is None:
            return None
        bs, bo = _string(sub, BASE_FRAME), _string(obj, BASE_FRAME)
        fs = _string(sub, FRAME) or sub.id
        fo = _string(obj, FRAME) or obj.id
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
        return sr.box_relations(sr.size_or_zero(_values(sub, SIZE)), rel[0], sr.size_or_zero(_values(obj, SIZE)),
                                rel[1], with_metrics)


__all__ = ["AauSpatialReasoner", "DATA_CODES", "OWNED_PROPERTIES"]
