"""Integration tests: the world model server node hosting AauSpatialReasoner, seen through a real tf2 Buffer.

A roscore and the test node come from the workspace conftest (``ros_node``); the server is started once for
the module: ``rosrun skiros2_world_model world_model_server_node _reasoners_pkgs:=[skiros2_std_reasoners]``.
"""

import contextlib
import os
import threading

import pytest
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import TransformStamped  # noqa: E402

import skiros2_msgs.msg as msgs  # noqa: E402
from skiros2_common.core.world_element import Element, reasoners  # noqa: E402
from skiros2_common.testing import NodeProcess, wait_for  # noqa: E402
from skiros2_std_reasoners import spatial_relations as sr  # noqa: E402
from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner  # noqa: E402


@pytest.fixture(scope="module")
def wm_server(ros_node, tmp_path_factory):
    folder = tmp_path_factory.mktemp("wm")
    proc = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                        "_reasoners_pkgs:=[skiros2_std_reasoners]", "_journal:=false", f"_workspace_dir:={folder}"],
                       ros_node.env, str(folder / "wm.log")).start()
    try:
        rospy.wait_for_service("/wm/get", timeout=60)  # advertised last
    except rospy.ROSException:
        proc.stop()
        pytest.fail(f"world model server did not start:\n{proc.output()[-3000:]}")
    yield proc
    proc.stop()
    assert "Traceback" not in proc.output(), proc.output()[-3000:]


@pytest.fixture(scope="module")
def wmi(wm_server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface
    saved = {k: dict(getattr(reasoners, k)) for k in ("by_name", "by_data_code", "by_relation", "by_property")}
    saved_loaded = reasoners.loaded
    reasoners.register(AauSpatialReasoner())    # this process's instance: real tf, made on first need
    yield WorldModelInterface("test_tf_link")
    for k, v in saved.items():
        setattr(reasoners, k, v)
    reasoners.loaded = saved_loaded


@pytest.fixture(scope="module")
def tf_buffer(ros_node):
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)
    yield buffer
    listener.unregister()


@pytest.fixture
def monitor(wm_server):
    got = []
    sub = rospy.Subscriber("/wm/monitor", msgs.WmMonitor, got.append)
    assert wait_for(lambda: got), "no latched /wm/monitor message: the subscriber did not connect"
    yield got
    sub.unregister()


def lookup(buffer, target, source):
    try:
        t = buffer.lookup_transform(target, source, rospy.Time(0)).transform
    except tf2_ros.TransformException:
        return None
    return (t.translation.x, t.translation.y, t.translation.z), (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)


def close(a, b, tol=1e-6):
    return a is not None and all(abs(x - y) <= tol for x, y in zip(a[0] + a[1], b[0] + b[1], strict=True))


def new_product(label, position, parent="skiros:Scene-0", **props):
    e = Element("skiros:Product", label)
    e.setData(":Position", list(position))
    e.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
    e.addRelation(parent, "skiros:contain", "-1")
    for k, v in props.items():
        e.setProperty(f"skiros:{k}", v)
    return e


@contextlib.contextmanager
def publishing(parent, child, offset):
    """Broadcasts parent -> child at 30 Hz while the block runs; ``offset`` (a dict x/y/z) may change meanwhile."""
    broadcaster = tf2_ros.TransformBroadcaster()
    stop = threading.Event()

    def publish():
        rate = rospy.Rate(30)
        while not stop.is_set() and not rospy.is_shutdown():
            d = TransformStamped()
            d.header.stamp = rospy.Time.now()
            d.header.frame_id = parent
            d.child_frame_id = child
            d.transform.translation.x = offset.get("x", 0.0)
            d.transform.translation.y = offset.get("y", 0.0)
            d.transform.translation.z = offset.get("z", 0.0)
            d.transform.rotation.w = 1.0
            broadcaster.sendTransform(d)
            rate.sleep()

    th = threading.Thread(target=publish, daemon=True)
    th.start()
    try:
        yield offset
    finally:
        stop.set()
        th.join(2)


def test_element_is_a_tf_frame_and_moves(wmi, tf_buffer):
    box = new_product("tf_box", (1.0, 2.0, 0.5))
    wmi.add_element(box)
    stored = wmi.get_element(box.id)
    assert stored.getProperty("skiros:BaseFrameId").value == "map"
    assert stored.getProperty("skiros:FrameId").value == box.id
    identity = (0.0, 0.0, 0.0, 1.0)
    assert wait_for(lambda: close(lookup(tf_buffer, "map", box.id), ((1.0, 2.0, 0.5), identity))), \
        lookup(tf_buffer, "map", box.id)

    q = sr.quaternion_from_euler(0, 0, 0.7)
    stored.setData(":Position", [-1.0, 0.5, 0.0])
    stored.setData(":Orientation", list(q))
    wmi.update_element_properties(stored)
    assert wait_for(lambda: close(lookup(tf_buffer, "map", box.id), ((-1.0, 0.5, 0.0), q)))

    # a child is published in its parent's frame: the chain composes in tf
    cup = new_product("tf_cup", (0.1, 0.0, 0.2), parent=box.id)
    wmi.add_element(cup)
    assert wmi.get_element(cup.id).getProperty("skiros:BaseFrameId").value == box.id
    expected = sr.compose(((-1.0, 0.5, 0.0), q), ((0.1, 0.0, 0.2), identity))
    assert wait_for(lambda: close(lookup(tf_buffer, "map", cup.id), expected))

    # one message per cycle carries every frame (the rate is measured by bench/bench_tf.py)
    from tf2_msgs.msg import TFMessage

    got = []
    sub = rospy.Subscriber("/tf", TFMessage, lambda m: got.append(
        (m._connection_header["callerid"], {t.child_frame_id for t in m.transforms})))
    assert wait_for(lambda: sum(1 for c, _ in got if c == "/wm") >= 5)
    sub.unregister()
    from_wm = [frames for c, frames in got if c == "/wm"]
    assert all({box.id, cup.id} <= frames for frames in from_wm), from_wm

    wmi.remove_element(box.id)            # recursive: the cup goes too


def test_linked_element_follows_static_and_dynamic_tf(wmi, monitor):
    static = tf2_ros.StaticTransformBroadcaster()
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id = "map"
    t.child_frame_id = "test_static_link"
    t.transform.translation.x, t.transform.translation.z = 0.3, 1.2
    t.transform.rotation.w = 1.0
    static.sendTransform(t)
    linked = new_product("linked_static", (0.0, 0.0, 0.0), LinkedToFrameId="test_static_link")
    wmi.add_element(linked)
    assert wait_for(lambda: wmi.get_element(linked.id).getData(":Position") == pytest.approx([0.3, 0.0, 1.2]))
    assert wait_for(lambda: any(m.action == "update" and m.author.startswith("AauSpatialReasoner")
                                and any(e.id == linked.id for e in m.elements) for m in monitor))

    # a dynamic frame, moving: the element keeps following
    with publishing("map", "test_moving_link", {"y": 0.0}) as pos:
        moving = new_product("linked_moving", (0.0, 0.0, 0.0), LinkedToFrameId="test_moving_link")
        wmi.add_element(moving)
        pos["y"] = 1.0
        assert wait_for(lambda: wmi.get_element(moving.id).getData(":Position")[1] == pytest.approx(1.0))
        pos["y"] = -2.5
        assert wait_for(lambda: wmi.get_element(moving.id).getData(":Position")[1] == pytest.approx(-2.5))
    wmi.remove_element(linked.id)
    wmi.remove_element(moving.id)


def test_linked_to_a_frame_published_below_an_element_frame(wmi):
    """Another node hangs a frame below an element's frame; an element linked to it resolves the whole chain."""
    base = new_product("chain_base", (1.0, 1.0, 0.0))
    wmi.add_element(base)
    with publishing(base.id, "test_below_element", {"z": 0.5}):
        follower = new_product("chain_follower", (0.0, 0.0, 0.0), LinkedToFrameId="test_below_element")
        wmi.add_element(follower)
        assert wait_for(lambda: wmi.get_element(follower.id).getData(":Position") == pytest.approx([1.0, 1.0, 0.5]))
    wmi.remove_element(follower.id)
    wmi.remove_element(base.id)


def test_compute_relations_through_the_interface(wmi):
    table = new_product("rel_table", (2.0, 0.0, 0.5))
    table.setData(":Size", [1.0, 1.0, 0.1])
    wmi.add_element(table)
    cup = new_product("rel_cup", (0.2, 0.0, 0.15), parent=table.id)
    cup.setData(":Size", [0.2, 0.2, 0.2])
    wmi.add_element(cup)
    far = new_product("rel_far", (5.0, -3.0, 0.65))
    far.setData(":Size", [0.2, 0.2, 0.2])
    wmi.add_element(far)
    assert wmi.get_relations(table.id, ":mZ", cup.id) == [{"src": table.id, "type": ":mZ", "dst": cup.id}]
    assert wmi.get_relations(table.id, ":diX", cup.id)
    assert wmi.get_relations(table.id, ":pX", cup.id) == []
    assert wmi.get_relations(cup.id, ":miZ", table.id)
    # different base frames: the client's reasoner asks tf
    assert wait_for(lambda: wmi.get_relations(cup.id, ":pX", far.id), timeout=3.0)
    assert wmi.get_relations(cup.id, ":piY", far.id)
    wmi.remove_element(table.id)
    wmi.remove_element(far.id)


def test_server_log_is_clean(wm_server):
    out = wm_server.output()
    assert "Loaded reasoner AauSpatialReasoner" in out, out[-2000:]
    assert "Publishing cycle failed" not in out
    assert os.path.exists(wm_server.log_path)


_COEXIST = """
import sys, time, rospy, tf2_ros
from skiros2_std_reasoners.tf_backend import RosTf
rospy.init_node("coexist", anonymous=True)
mine = RosTf(skip_own=False)      # subscribes first: its message class decodes /tf for the whole process
buffer = tf2_ros.Buffer()
listener = tf2_ros.TransformListener(buffer)
deadline = time.time() + 15
while time.time() < deadline:
    pose = mine.lookup("map", "coexist_frame")
    if pose and buffer.can_transform("map", "coexist_frame", rospy.Time(0)):
        print("OK", pose, flush=True)
        sys.exit(0)
    time.sleep(0.1)
print("FAILED", pose, flush=True)
sys.exit(1)
"""


def test_reasoner_listener_and_a_standard_listener_share_the_topic(ros_node, tmp_path):
    """rospy decodes a topic with the class of its first subscriber: LazyTFMessage must serve tf2's listener too."""
    import subprocess
    import sys
    static = tf2_ros.StaticTransformBroadcaster()
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id = "map"
    t.child_frame_id = "coexist_frame"
    t.transform.translation.x = 4.0
    t.transform.rotation.w = 1.0
    static.sendTransform(t)
    out = subprocess.run([sys.executable, "-c", _COEXIST], env=ros_node.env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and "OK ((4.0" in out.stdout, out.stdout + out.stderr[-2000:]
