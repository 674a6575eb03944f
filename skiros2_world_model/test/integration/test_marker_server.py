"""Integration tests of the interactive-marker server (node marker_server_node) against the real world model server.

What RViz does is simulated: the test subscribes to ``/wm_markers/update`` (the markers it would draw) and
publishes ``visualization_msgs/InteractiveMarkerFeedback`` on ``/wm_markers/feedback`` (a drag), more than 1 s
after the marker was created (interactive_markers drops feedback from a new client before that).
"""

import time

import pytest
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import Pose  # noqa: E402
from visualization_msgs.msg import (  # noqa: E402
    InteractiveMarkerFeedback,
    InteractiveMarkerInit,
    InteractiveMarkerUpdate,
)

import skiros2_msgs.msg as msgs  # noqa: E402
import skiros2_msgs.srv as srvs  # noqa: E402
from skiros2_common.core.world_element import Element  # noqa: E402
from skiros2_common.testing import NodeProcess, wait_for  # noqa: E402


@pytest.fixture(scope="module")
def nodes(ros_node, tmp_path_factory):
    logs = tmp_path_factory.mktemp("markers")
    workspace = tmp_path_factory.mktemp("wm_workspace")       # scene files are saved here, not in the sources
    wm = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                      "_reasoners_pkgs:=[skiros2_std_reasoners]", "_journal:=false", f"_workspace_dir:={workspace}"],
                     ros_node.env, str(logs / "wm.log")).start()
    markers = None
    try:
        rospy.wait_for_service("/wm/get", timeout=60)  # advertised last
        markers = NodeProcess(["rosrun", "skiros2_world_model", "marker_server_node", "__name:=wm_markers"],
                              ros_node.env, str(logs / "markers.log")).start()
        rospy.wait_for_service("/wm_markers/select", timeout=30)
    except rospy.ROSException:
        out = wm.output()[-2000:] + (markers.output()[-2000:] if markers else "")
        for p in (markers, wm):
            if p:
                p.stop()
        pytest.fail(f"nodes did not start:\n{out}")
    yield wm, markers
    markers.stop()
    wm.stop()
    assert "Traceback" not in markers.output(), markers.output()[-3000:]


@pytest.fixture(scope="module")
def wmi(nodes):
    """A world model interface; the spatial reasoner is registered in this process for ``Element.setData``."""
    from skiros2_common.core.world_element import reasoners
    from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface
    saved = {k: dict(getattr(reasoners, k)) for k in ("by_name", "by_data_code", "by_relation", "by_property")}
    saved_loaded = reasoners.loaded
    reasoners.register(AauSpatialReasoner())
    yield WorldModelInterface("test_markers")
    for k, v in saved.items():
        setattr(reasoners, k, v)
    reasoners.loaded = saved_loaded


class MarkerView:
    """What an RViz display would know: the markers of the server, as RViz's client builds them: the latched full
    state once (``update_full``), then the updates that come after it (by ``seq_num``)."""

    def __init__(self):
        self.markers = {}
        self.created = {}
        self.init_seq = None
        self.sub = rospy.Subscriber("/wm_markers/update", InteractiveMarkerUpdate, self._on_update)
        self.init_sub = rospy.Subscriber("/wm_markers/update_full", InteractiveMarkerInit, self._on_init)

    def connected(self):
        return self.sub.get_num_connections() > 0 and self.init_seq is not None

    def _add(self, markers):
        for m in markers:
            self.markers[m.name] = m
            self.created.setdefault(m.name, time.monotonic())

    def _on_init(self, msg):
        if self.init_seq is None:          # later full states are for clients that connect later
            self.init_seq = msg.seq_num
            self._add(msg.markers)

    def _on_update(self, msg):
        if self.init_seq is None or msg.seq_num <= self.init_seq:
            return                          # already in the full state (or before it)
        self._add(msg.markers)
        for p in msg.poses:
            if p.name in self.markers:
                self.markers[p.name].pose = p.pose
        for name in msg.erases:
            self.markers.pop(name, None)


@pytest.fixture(scope="module")
def view(nodes):
    v = MarkerView()
    assert wait_for(v.connected, timeout=10), "no connection to the marker server's topics"
    yield v
    v.sub.unregister()
    v.init_sub.unregister()


@pytest.fixture(scope="module")
def feedback_pub(nodes):
    pub = rospy.Publisher("/wm_markers/feedback", InteractiveMarkerFeedback, queue_size=10)
    assert wait_for(lambda: pub.get_num_connections() > 0, timeout=10)
    return pub


def add_box(wmi, label, position, size=None):
    e = Element("skiros:Product", label)
    e.setData(":Position", list(position))
    e.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
    if size:
        e.setData(":Size", list(size))
    e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(e)
    return e


def test_markers_follow_the_world_model(wmi, view):
    box = add_box(wmi, "marker_box", (1.0, 0.0, 0.2), size=(0.3, 0.2, 0.1))
    plain = add_box(wmi, "marker_plain", (0.0, 1.0, 0.0))
    m = wait_for(lambda: view.markers.get(box.id))
    assert m is not None, sorted(view.markers)
    assert m.header.frame_id == "map" and m.description == "marker_box"
    assert (m.pose.position.x, m.pose.position.z) == pytest.approx((1.0, 0.2))
    cube = m.controls[0].markers[0]
    assert (cube.scale.x, cube.scale.y, cube.scale.z) == pytest.approx((0.3, 0.2, 0.1))
    modes = sorted(c.interaction_mode for c in m.controls[1:])
    assert len(modes) == 6                                   # move and rotate on 3 axes
    p = wait_for(lambda: view.markers.get(plain.id))
    assert p.controls[0].markers[0].scale.x == pytest.approx(0.1)  # default size

    stored = wmi.get_element(box.id)
    stored.setData(":Position", [2.0, -1.0, 0.2])
    wmi.update_element_properties(stored)
    assert wait_for(lambda: view.markers[box.id].pose.position.x == pytest.approx(2.0))
    wmi.remove_element(plain.id)
    assert wait_for(lambda: plain.id not in view.markers)


def test_feedback_moves_the_element_and_its_frame(wmi, view, feedback_pub):
    box = add_box(wmi, "dragged_box", (0.5, 0.5, 0.0))
    assert wait_for(lambda: box.id in view.markers)
    time.sleep(max(0.0, 1.3 - (time.monotonic() - view.created[box.id])))  # > 1 s after creation (gotcha)
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)
    try:
        target = Pose()
        target.position.x, target.position.y, target.position.z = -0.4, 0.8, 0.3
        target.orientation.z, target.orientation.w = 0.6, 0.8
        for step in range(5):                               # a drag: several pose updates, then mouse-up
            fb = InteractiveMarkerFeedback()
            fb.header.frame_id = "map"
            fb.header.stamp = rospy.Time.now()
            fb.client_id = "/rviz/InteractiveMarkers"
            fb.marker_name = box.id
            fb.control_name = "move_x"
            fb.event_type = InteractiveMarkerFeedback.POSE_UPDATE
            fb.pose.position.x = 0.5 + (target.position.x - 0.5) * (step + 1) / 5
            fb.pose.position.y = 0.5 + (target.position.y - 0.5) * (step + 1) / 5
            fb.pose.position.z = target.position.z * (step + 1) / 5
            fb.pose.orientation = target.orientation
            feedback_pub.publish(fb)
            time.sleep(0.05)
        fb.event_type = InteractiveMarkerFeedback.MOUSE_UP
        feedback_pub.publish(fb)

        def moved():
            e = wmi.get_element(box.id)
            return e.getData(":Position") == pytest.approx([-0.4, 0.8, 0.3], abs=1e-9) and \
                e.getData(":Orientation") == pytest.approx([0.0, 0.0, 0.6, 0.8], abs=1e-9)

        assert wait_for(moved), wmi.get_element(box.id).printState(True)
        stored = wmi.get_element(box.id)
        assert stored.getProperty("skiros:BaseFrameId").value == "map"
        assert stored.hasProperty("skiros:DiscreteReasoner", "AauSpatialReasoner")
        assert stored.hasRelation("skiros:Scene-0", "skiros:contain", "-1")

        def frame_moved():
            try:
                t = buffer.lookup_transform("map", box.id, rospy.Time(0)).transform
            except tf2_ros.TransformException:
                return False
            return (t.translation.x, t.translation.y, t.rotation.z) == pytest.approx((-0.4, 0.8, 0.6))

        assert wait_for(frame_moved)
    finally:
        listener.unregister()
    wmi.remove_element(box.id)


def test_early_feedback_is_dropped_by_interactive_markers(wmi, view, feedback_pub):
    """The gotcha the other test works around: feedback < 1 s after creation changes nothing."""
    box = add_box(wmi, "early_box", (3.0, 0.0, 0.0))
    assert wait_for(lambda: box.id in view.markers)
    fb = InteractiveMarkerFeedback(client_id="/rviz/early", marker_name=box.id,
                                   event_type=InteractiveMarkerFeedback.MOUSE_UP)
    fb.header.frame_id = "map"
    fb.pose.position.x, fb.pose.orientation.w = 9.0, 1.0
    feedback_pub.publish(fb)
    time.sleep(0.5)
    assert wmi.get_element(box.id).getData(":Position")[0] == pytest.approx(3.0)
    # positive control: the same feedback, once the second has passed, does move it (the handler is alive)
    fb.pose.position.x = 7.0

    def moved():
        feedback_pub.publish(fb)
        return wmi.get_element(box.id).getData(":Position")[0] == pytest.approx(7.0)

    assert wait_for(moved, 15.0, 0.2)
    wmi.remove_element(box.id)


def test_select_service(wmi, view):
    a = add_box(wmi, "sel_a", (0.0, 0.0, 1.0))
    b = add_box(wmi, "sel_b", (0.0, 0.0, 2.0))
    assert wait_for(lambda: a.id in view.markers and b.id in view.markers)
    select = rospy.ServiceProxy("/wm_markers/select", srvs.WmModify)
    res = select(srvs.WmModifyRequest(action="update", elements=[msgs.WmElement(id=a.id)]))
    assert [m.id for m in res.elements] == [a.id]
    assert wait_for(lambda: b.id not in view.markers and a.id in view.markers)
    res = select(srvs.WmModifyRequest(action="add", elements=[msgs.WmElement(id=b.id)]))
    assert sorted(m.id for m in res.elements) == sorted([a.id, b.id])
    res = select(srvs.WmModifyRequest(action="none"))
    assert res.elements == []
    assert wait_for(lambda: a.id not in view.markers)
    with pytest.raises(rospy.ServiceException):
        select(srvs.WmModifyRequest(action="bogus"))
    res = select(srvs.WmModifyRequest(action="all"))
    assert {a.id, b.id} <= {m.id for m in res.elements}
    assert wait_for(lambda: a.id in view.markers and b.id in view.markers)
    wmi.remove_element(a.id)
    wmi.remove_element(b.id)


def test_highlight_topic_colours_the_element_and_shows_it_whatever_the_selection(wmi, view):
    from std_msgs.msg import String

    from skiros2_world_model.ros.marker_server import HIGHLIGHT_COLOUR, NORMAL_COLOUR

    def colour(eid):
        m = view.markers.get(eid)
        c = m.controls[0].markers[0].color if m is not None else None
        return None if c is None else pytest.approx((c.r, c.g, c.b, c.a), abs=1e-6)

    a = add_box(wmi, "lit_a", (1.0, 1.0, 1.0))
    b = add_box(wmi, "lit_b", (1.0, 1.0, 2.0))
    pub = rospy.Publisher("/wm_markers/highlight", String, queue_size=1, latch=True)
    select = rospy.ServiceProxy("/wm_markers/select", srvs.WmModify)
    try:
        assert wait_for(lambda: colour(a.id) == NORMAL_COLOUR and colour(b.id) == NORMAL_COLOUR)
        pub.publish(String(data=a.id))
        assert wait_for(lambda: colour(a.id) == HIGHLIGHT_COLOUR), view.markers.get(a.id)
        assert colour(b.id) == NORMAL_COLOUR
        pub.publish(String(data=b.id))                  # moves to b; a is drawn as before
        assert wait_for(lambda: colour(b.id) == HIGHLIGHT_COLOUR and colour(a.id) == NORMAL_COLOUR)
        select(srvs.WmModifyRequest(action="none"))      # nothing selected: only the highlighted one is shown
        assert wait_for(lambda: a.id not in view.markers and b.id in view.markers)
        pub.publish(String(data=""))
        assert wait_for(lambda: b.id not in view.markers)
    finally:
        select(srvs.WmModifyRequest(action="all"))
        pub.unregister()
        wmi.remove_element(a.id)
        wmi.remove_element(b.id)


def test_markers_resync_after_a_scene_reload(wmi, view):
    box = add_box(wmi, "reload_box", (0.0, 2.0, 0.0))
    assert wait_for(lambda: box.id in view.markers)
    load_save = rospy.ServiceProxy("/wm/load_and_save", srvs.WoLoadAndSave)
    assert load_save(srvs.WoLoadAndSaveRequest(action="save", filename="marker_test.turtle", context="scene")).ok
    wmi.remove_element(box.id)
    assert wait_for(lambda: box.id not in view.markers)
    assert load_save(srvs.WoLoadAndSaveRequest(action="load", filename="marker_test.turtle", context="scene")).ok
    assert wait_for(lambda: box.id in view.markers)
    wmi.remove_element(box.id)


def test_marker_server_started_before_the_world_model_waits_for_it(ros_node, tmp_path):
    """Launch order does not matter: in namespace /early the marker server starts first and waits."""
    env = dict(ros_node.env, ROS_NAMESPACE="/early")
    markers = NodeProcess(["rosrun", "skiros2_world_model", "marker_server_node", "__name:=wm_markers"],
                          dict(env, SKIROS2_WM_TIMEOUT="0.5"), str(tmp_path / "markers.log")).start()
    wm = None
    try:
        time.sleep(2.0)
        assert markers.alive(), markers.output()
        wm = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                          "_reasoners_pkgs:=[skiros2_std_reasoners]", "_journal:=false",
                          f"_workspace_dir:={tmp_path}"], env, str(tmp_path / "wm.log")).start()
        rospy.wait_for_service("/early/wm_markers/select", timeout=30)
        select = rospy.ServiceProxy("/early/wm_markers/select", srvs.WmModify)
        assert select(srvs.WmModifyRequest(action="all")).elements == []
        assert "Waiting for the world model server" in markers.output()
    finally:
        markers.stop()
        if wm is not None:
            wm.stop()
