"""RViz interactive markers for world-model elements: drag an element in RViz, its pose changes in the world model.

Node ``marker_server_node`` (default name ``wm_markers``). For every scene element with a pose
(``skiros:PositionX/Y/Z`` and ``skiros:BaseFrameId``) — or only the selected ones — it shows a 6-DOF
interactive marker named by the element id, in the element's BaseFrameId, with a box of the element's
``skiros:SizeX/Y/Z`` (0.1 m where missing). Markers follow the world model through ``wm/monitor``.
A POSE_UPDATE from RViz is written back with ``update_element_properties`` (restricted to the spatial
reasoner's properties), so the spatial reasoner moves the element's tf frame; updates are coalesced to
``~write_rate`` Hz while dragging and flushed on mouse-up.

Topics: ``<topic_ns>/update``, ``<topic_ns>/update_full``, ``<topic_ns>/feedback`` (``~topic_ns``, default the
node's name, e.g. ``/wm_markers``: the RViz "InteractiveMarkers" display's update topic is
``/wm_markers/update``).

Parameters: ``~show_all`` (bool, default true: every element with a pose), ``~selected`` (list of ids shown
when show_all is false), ``~write_rate`` (Hz, default 20), ``~default_size`` (m, default 0.1),
``~reasoner`` (the property filter of the write-back, default ``AauSpatialReasoner``).

Topic ``~highlight`` (std_msgs/String, an element id; "" for none): that element's marker is drawn in the
highlight colour and shown whatever the selection is (the SkiROS2 GUI publishes the element selected in its
World Model tab here).

Service ``~select`` (skiros2_msgs/WmModify, only ``action`` and ``elements[].id`` are read):
``add`` / ``remove`` add or remove ids from the selection and show only the selection; ``update`` replaces
the selection; ``all`` shows every element with a pose again; ``none`` clears the selection. The answer lists
the ids now shown. Example::

    rosservice call /wm_markers/select "{action: 'update', elements: [{id: 'skiros:Product-3'}]}"
"""

import math
import threading
import time

import rospy
from geometry_msgs.msg import Pose
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from std_msgs.msg import Header, String
from visualization_msgs.msg import InteractiveMarker, InteractiveMarkerControl, InteractiveMarkerFeedback, Marker

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core import geometry as geo
from skiros2_common.core.vocabulary import BASE_FRAME_ID, SCENE_ROOT

__all__ = ["MarkerServer", "element_pose", "make_marker", "main"]

_TAG = "wm_markers"
_DRAG_HOLD = 1.0   # s after the last feedback during which world-model echoes do not move the marker


def element_pose(e):
    """``(frame, (x, y, z), (qx, qy, qz, qw))`` of an element with a pose and a BaseFrameId, else None."""
    frame = geo.element_values(e, (BASE_FRAME_ID,))[0]
    pose = geo.element_pose(e)
    if not frame or not isinstance(frame, str) or pose is None:
        return None
    return frame, pose[0], pose[1]


def element_size(e, default=0.1):
    """The element's size, ``default`` for each axis that is missing, not finite or not positive."""
    return tuple(v if math.isfinite(v) and v > 0 else default for v in geo.element_size(e, default))


def _pose_msg(position, orientation):
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = position
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = orientation
    return pose


def _axis_control(name, mode, x, y, z):
    c = InteractiveMarkerControl()
    c.name = name
    s = math.sqrt(0.5)
    c.orientation.w, c.orientation.x, c.orientation.y, c.orientation.z = s, x * s, y * s, z * s
    c.interaction_mode = mode
    return c


NORMAL_COLOUR = (0.3, 0.6, 0.9, 0.6)
HIGHLIGHT_COLOUR = (1.0, 0.55, 0.1, 0.85)


def make_marker(e, default_size=0.1, highlighted=False):
    """The 6-DOF interactive marker of an element (None without a pose): a box of its size, move/rotate rings."""
    pose = element_pose(e)
    if pose is None:
        return None
    frame, position, orientation = pose
    size = element_size(e, default_size)
    m = InteractiveMarker()
    m.header.frame_id = frame           # stamp 0: the server keeps this header when applying feedback
    m.name = e.id
    m.description = e.label or e.id
    m.pose = _pose_msg(position, orientation)
    m.scale = max(max(size) * 1.5, 0.15)
    box = Marker()
    box.type = Marker.CUBE
    box.scale.x, box.scale.y, box.scale.z = size
    box.color.r, box.color.g, box.color.b, box.color.a = HIGHLIGHT_COLOUR if highlighted else NORMAL_COLOUR
    body = InteractiveMarkerControl()
    body.name = "box"
    body.always_visible = True
    body.interaction_mode = InteractiveMarkerControl.NONE
    body.markers.append(box)
    m.controls.append(body)
    for axis, (x, y, z) in (("x", (1, 0, 0)), ("z", (0, 1, 0)), ("y", (0, 0, 1))):
        m.controls.append(_axis_control(f"rotate_{axis}", InteractiveMarkerControl.ROTATE_AXIS, x, y, z))
        m.controls.append(_axis_control(f"move_{axis}", InteractiveMarkerControl.MOVE_AXIS, x, y, z))
    return m


def _poses_differ(a, b, tol=1e-6):
    pa, pb = a.position, b.position
    oa, ob = a.orientation, b.orientation
    return any(abs(x - y) > tol for x, y in ((pa.x, pb.x), (pa.y, pb.y), (pa.z, pb.z), (oa.x, ob.x),
                                             (oa.y, ob.y), (oa.z, ob.z), (oa.w, ob.w)))


class MarkerServer:
    """Interactive markers of world-model elements (see the module docstring).

    Args:
        wmi: a WorldModelInterface (default: one made here, which waits for the world model server).
        topic_ns: namespace of the interactive-marker topics (default: the node's name).
        show_all: show every element with a pose (else only ``selected``).
        selected: ids shown when show_all is False.
        write_rate: most world-model writes per second and element while dragging.
        default_size: box edge (m) where the element has no size.
        reasoner: property filter of the write-back (the spatial reasoner's class name).
    """

    def __init__(self, wmi=None, topic_ns=None, show_all=True, selected=(), write_rate=20.0, default_size=0.1,
                 reasoner="AauSpatialReasoner"):
        if wmi is None:
            from skiros2_world_model.ros.world_model_interface import WorldModelInterface
            wmi = WorldModelInterface("wm_markers")
        self._wmi = wmi
        self._server = InteractiveMarkerServer(topic_ns or rospy.get_name())
        self._lock = threading.RLock()
        self._elements = {}            # id -> Element with a pose (every one in the scene, shown or not)
        self._shown = {}               # id -> (frame, size, label) of the marker on the server
        self._show_all = bool(show_all)
        self._selected = set(selected)
        self._highlight = ""
        self._pending = {}             # id -> (frame, Pose) to write to the world model
        self._flush = set()
        self._last_feedback = {}       # id -> monotonic time of the last feedback
        self._last_snapshot = None
        self._resync_needed = True
        self._dirty = False
        self._period = 1.0 / max(float(write_rate), 1.0)
        self._default_size = float(default_size)
        self._reasoner = reasoner
        self._wake = threading.Event()
        self._stopped = threading.Event()
        self._select_srv = rospy.Service("~select", srvs.WmModify, self._on_select)
        self._highlight_sub = rospy.Subscriber("~highlight", String, self._on_highlight, queue_size=1)
        self._wmi.set_monitor_cb(self._on_monitor)
        self.resync()
        self._thread = threading.Thread(target=self._loop, name="wm_markers", daemon=True)
        self._thread.start()

    # --- world model -> markers ----------------------------------------------------------------------
    def resync(self):
        """Rebuilds every marker from the scene (at start, after a reset or a gap in the snapshot chain)."""
        try:
            elements, snapshot = self._wmi.get_scene()
        except Exception as e:  # noqa: BLE001 - the server may be restarting: try again in the loop
            log.warn(_TAG, f"Cannot read the scene ({e}); retrying")
            with self._lock:
                self._resync_needed = True
            return False
        with self._lock:
            self._resync_needed = False
            self._last_snapshot = snapshot
            self._elements = {e.id: e for e in elements if e.id != SCENE_ROOT and element_pose(e) is not None}
            self._refresh_all()
        return True

    def _on_monitor(self, msg):
        with self._lock:
            chained = self._last_snapshot is None or msg.prev_snapshot_id == self._last_snapshot
            self._last_snapshot = msg.snapshot_id
            if not chained or msg.action in ("reset", "remove_recursive"):
                self._resync_needed = True
                self._wake.set()
                return
            if not msg.elements:
                return                     # a relation change: poses are properties
            for m in msg.elements:
                if msg.action == msgs.WmMonitor.REMOVE:
                    self._elements.pop(m.id, None)
                    self._refresh(m.id)
                    continue
                try:
                    e = utils.msg2element(m)
                except Exception as ex:  # noqa: BLE001 - one bad element must not stop the others
                    log.warn(_TAG, f"Ignoring element {m.id}: {ex}")
                    continue
                if e.id == SCENE_ROOT:
                    continue
                if element_pose(e) is None:
                    self._elements.pop(e.id, None)
                else:
                    self._elements[e.id] = e
                self._refresh(e.id)

    def _wanted(self, eid):
        return eid in self._elements and (self._show_all or eid in self._selected or eid == self._highlight)

    def _refresh_all(self):
        for eid in set(self._shown) | set(self._elements):
            self._refresh(eid)

    def _refresh(self, eid):
        """Brings the marker of ``eid`` in line with the element (insert, move, erase)."""
        if not self._wanted(eid):
            if self._shown.pop(eid, None) is not None:
                self._server.erase(eid)
                self._dirty = True
            return
        e = self._elements[eid]
        frame, position, orientation = element_pose(e)
        size = element_size(e, self._default_size)
        shown = self._shown.get(eid)
        highlighted = eid == self._highlight
        if shown != (frame, size, e.label, highlighted):
            marker = make_marker(e, self._default_size, highlighted)
            self._server.insert(marker, self._on_feedback)
            self._shown[eid] = (frame, size, e.label, highlighted)
            self._dirty = True
            return
        if time.monotonic() - self._last_feedback.get(eid, -1e9) < _DRAG_HOLD:
            return                         # being dragged: RViz leads, the world model follows
        current = self._server.get(eid)
        pose = _pose_msg(position, orientation)
        if current is None or _poses_differ(current.pose, pose):
            if not self._server.setPose(eid, pose, Header(frame_id=frame)):
                self._server.insert(make_marker(e, self._default_size, highlighted), self._on_feedback)  # pending
            self._dirty = True

    # --- markers -> world model ----------------------------------------------------------------------
    def _on_feedback(self, feedback):
        if feedback.event_type not in (InteractiveMarkerFeedback.POSE_UPDATE, InteractiveMarkerFeedback.MOUSE_UP):
            return
        with self._lock:
            eid = feedback.marker_name
            if eid not in self._shown:
                return
            self._last_feedback[eid] = time.monotonic()
            frame = feedback.header.frame_id or self._shown[eid][0]
            self._pending[eid] = (frame, feedback.pose)
            if feedback.event_type == InteractiveMarkerFeedback.MOUSE_UP:
                self._flush.add(eid)
                self._wake.set()

    def _write(self, eid, frame, pose):
        """Writes one element's pose (in ``frame``) to the world model; the stored element is read first."""
        try:
            e = self._wmi.get_element(eid)
        except Exception as ex:  # noqa: BLE001 - removed meanwhile
            log.warn(_TAG, f"Cannot move {eid}: {ex}")
            return False
        p, o = pose.position, pose.orientation
        geo.set_element_pose(e, ((p.x, p.y, p.z), (o.x, o.y, o.z, o.w)), frame)
        try:
            self._wmi.update_element_properties(e, self._reasoner)
        except Exception as ex:  # noqa: BLE001 - the server refused it: say so and go on
            log.warn(_TAG, f"Cannot move {eid}: {ex}")
            return False
        return True

    def _loop(self):
        next_write = time.monotonic()
        while not self._stopped.is_set() and not rospy.is_shutdown():
            self._wake.wait(self._period)
            self._wake.clear()
            if self._resync_needed:
                if not self.resync():
                    self._stopped.wait(1.0)
            now = time.monotonic()
            with self._lock:
                if now >= next_write:
                    todo, self._pending = self._pending, {}
                    next_write = now + self._period
                else:
                    todo = {eid: self._pending.pop(eid) for eid in list(self._flush) if eid in self._pending}
                self._flush.clear()
            for eid, (frame, pose) in todo.items():
                self._write(eid, frame, pose)
            with self._lock:
                if self._dirty:
                    self._dirty = False
                    self._server.applyChanges()

    # --- selection -----------------------------------------------------------------------------------
    def select(self, action, ids=()):
        """Changes what is shown: add, remove, update (replace), all, none (see the module docstring).

        Returns the ids shown now. Raises ValueError: unknown action.
        """
        ids = {i for i in ids if i}
        with self._lock:
            if action == "add":
                self._selected |= ids
                self._show_all = False
            elif action == "remove":
                self._selected -= ids
                self._show_all = False
            elif action == "update":
                self._selected = set(ids)
                self._show_all = False
            elif action == "all":
                self._show_all = True
            elif action == "none":
                self._selected = set()
                self._show_all = False
            else:
                raise ValueError(f"unknown select action {action!r} (use add, remove, update, all or none)")
            self._refresh_all()
            if self._dirty:
                self._dirty = False
                self._server.applyChanges()
            return sorted(self._shown)

    def _on_highlight(self, msg):
        with self._lock:
            before, self._highlight = self._highlight, msg.data
            for eid in {before, msg.data} - {""}:
                self._refresh(eid)
            if self._dirty:
                self._dirty = False
                self._server.applyChanges()

    def _on_select(self, req):
        try:
            shown = self.select(req.action, [m.id for m in req.elements])
        except ValueError as e:
            raise rospy.ServiceException(str(e)) from None
        return srvs.WmModifyResponse(elements=[msgs.WmElement(id=i) for i in shown])

    @property
    def shown(self):
        with self._lock:
            return sorted(self._shown)

    def shutdown(self):
        self._stopped.set()
        self._wake.set()
        self._wmi.set_monitor_cb(None)
        self._select_srv.shutdown()
        self._highlight_sub.unregister()
        self._thread.join(2.0)
        self._server.clear()
        self._server.applyChanges()


def main(argv=None):
    """Entry point of ``marker_server_node``."""
    rospy.init_node("wm_markers", argv=argv)
    from skiros2_world_model.ros.world_model_interface import WmException, WorldModelInterface
    wmi = None
    while wmi is None and not rospy.is_shutdown():
        try:
            wmi = WorldModelInterface("wm_markers")
        except WmException as e:
            log.warn(_TAG, f"Waiting for the world model server: {e}")
            rospy.sleep(1.0)
    if wmi is None:
        return
    server = MarkerServer(wmi=wmi, topic_ns=rospy.get_param("~topic_ns", rospy.get_name()),
                          show_all=rospy.get_param("~show_all", True),
                          selected=rospy.get_param("~selected", []),
                          write_rate=rospy.get_param("~write_rate", 20.0),
                          default_size=rospy.get_param("~default_size", 0.1),
                          reasoner=rospy.get_param("~reasoner", "AauSpatialReasoner"))
    rospy.on_shutdown(server.shutdown)
    log.info(_TAG, f"Interactive markers on {server._server.topic_ns}/update ({len(server.shown)} shown)")
    rospy.spin()
