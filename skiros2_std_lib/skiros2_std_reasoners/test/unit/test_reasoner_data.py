"""Unit tests of AauSpatialReasoner's element properties and data codes (no ROS master)."""

import math

import genpy
import pytest
from geometry_msgs.msg import Pose, PoseStamped, TransformStamped

from skiros2_common.core.world_element import Element
from skiros2_std_reasoners.aau_spatial_reasoner import DATA_CODES, AauSpatialReasoner


@pytest.fixture
def element(reasoner):
    e = Element("skiros:Product", "box", "skiros:Product-7")
    reasoner.addProperties(e)
    return e


def test_add_properties_are_typed_and_empty(element):
    assert element.hasProperty("skiros:DiscreteReasoner", "AauSpatialReasoner")
    for key in ("skiros:PositionX", "skiros:OrientationW", "skiros:SizeZ", "skiros:TfTimeStamp"):
        prop = element.getProperty(key)
        assert prop.dataType() is float and prop.values == []
    for key in ("skiros:BaseFrameId", "skiros:FrameId"):
        assert element.getProperty(key).dataType() is str and not element.getProperty(key).isSpecified()
    assert element.getProperty("skiros:PublishTf").values == [True]


def test_add_properties_keeps_values_already_set(reasoner):
    e = Element("skiros:Product")
    e.setProperty("skiros:PublishTf", False)
    e.setProperty("skiros:PositionX", 2.5)
    reasoner.addProperties(e)
    assert e.getProperty("skiros:PublishTf").value is False
    assert e.getProperty("skiros:PositionX").value == 2.5


def test_remove_properties(element, reasoner):
    reasoner.removeProperties(element)
    assert not element.hasProperty("skiros:PositionX")
    assert not element.hasProperty("skiros:DiscreteReasoner", "AauSpatialReasoner")


def test_associated_lists(reasoner):
    assert reasoner.getAssociatedData() == list(DATA_CODES)
    assert len(reasoner.getAssociatedRelations()) == 41
    props = reasoner.getAssociatedProperties()
    for key in ("skiros:PositionX", "skiros:OrientationW", "skiros:SizeY", "skiros:BaseFrameId", "skiros:FrameId",
                "skiros:PublishTf", "skiros:LinkedToFrameId", "skiros:TfTimeStamp", "skiros:VelocityX"):
        assert key in props


def test_element_data_codes_through_the_registry(element):
    assert not element.hasData(":Position")
    assert element.getData(":Position") == [None, None, None]
    element.setData(":Position", [1, 2, 3])
    element.setData(":Orientation", [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
    element.setData(":Size", [0.1, 0.2, 0.3])
    assert element.getProperty("skiros:PositionX").value == 1.0
    assert element.getData(":Position") == [1.0, 2.0, 3.0]
    assert element.hasData(":Pose") and element.hasData(":Size")
    assert element.getData(":Pose") == ([1.0, 2.0, 3.0], pytest.approx([0, 0, math.sqrt(0.5), math.sqrt(0.5)]))
    assert element.getData(":OrientationEuler") == pytest.approx([0, 0, math.pi / 2])
    assert element.getData(":Size") == [0.1, 0.2, 0.3]
    element.setData(":OrientationEuler", [0, 0, math.pi])
    assert element.getData(":Orientation") == pytest.approx([0, 0, 1, 0], abs=1e-12)
    element.setData(":Pose", ([4, 5, 6], [0, 0, 0, 1]))
    assert element.getData(":Position") == [4.0, 5.0, 6.0]


def test_message_codes(element, reasoner):
    assert element.getData(":PoseMsg") is None
    assert not element.hasData(":PoseStampedMsg")
    element.setData(":Position", [1, 2, 3])
    msg = element.getData(":PoseMsg")
    assert isinstance(msg, Pose) and msg.position.z == 3.0 and msg.orientation.w == 1.0  # orientation missing: identity
    element.setData(":Orientation", [0, 0, 0, 1])
    assert not element.hasData(":PoseStampedMsg")  # no BaseFrameId
    element.setProperty("skiros:BaseFrameId", "map")
    element.setProperty("skiros:FrameId", "skiros:Product-7")
    assert element.hasData(":PoseStampedMsg") and element.hasData(":TransformMsg")
    ps = element.getData(":PoseStampedMsg")
    assert isinstance(ps, PoseStamped) and ps.header.frame_id == "map" and ps.header.stamp == genpy.Time(0)
    tf = element.getData(":TransformMsg")
    assert isinstance(tf, TransformStamped)
    assert (tf.header.frame_id, tf.child_frame_id, tf.transform.translation.y) == ("map", "skiros:Product-7", 2.0)

    ps.header.frame_id = "table"
    ps.header.stamp = genpy.Time(12, 500000000)
    ps.pose.position.x = -1.0
    element.setData(":PoseStampedMsg", ps)
    assert element.getProperty("skiros:BaseFrameId").value == "table"
    assert element.getProperty("skiros:TfTimeStamp").value == 12.5
    assert element.getData(":PoseStampedMsg").header.stamp == genpy.Time(12, 500000000)
    assert element.getData(":Position") == [-1.0, 2.0, 3.0]

    tf.header.frame_id = "world"
    tf.transform.rotation.z, tf.transform.rotation.w = 1.0, 0.0
    element.setData(":TransformMsg", tf)
    assert element.getProperty("skiros:BaseFrameId").value == "world"
    assert element.getData(":Orientation") == [0.0, 0.0, 1.0, 0.0]

    p = Pose()
    p.position.x, p.orientation.w = 9.0, 1.0
    element.setData(":PoseMsg", p)
    assert element.getData(":Position") == [9.0, 0.0, 0.0]


def test_bad_input_is_logged_and_ignored(element, reasoner, caplog):
    element.setData(":Position", [1, 2, 3])
    reasoner.setData(element, [1, 2], ":Position")
    assert element.getData(":Position") == [1.0, 2.0, 3.0]
    assert reasoner.getData(element, ":Nope") is None
    assert reasoner.hasData(element, ":Nope") is False
    assert any("3 values expected" in r.getMessage() for r in caplog.records)
    assert any("unknown code" in r.getMessage() for r in caplog.records)


def test_plugin_is_a_leaf_discrete_reasoner():
    from skiros2_common.core.discrete_reasoner import DiscreteReasoner
    from skiros2_common.tools.plugin_loader import PluginLoader
    loader = PluginLoader()
    loader.load("skiros2_std_reasoners", DiscreteReasoner)
    assert [c.__name__ for c in loader] == ["AauSpatialReasoner"]
    assert AauSpatialReasoner().getAssociatedData()  # constructing it needs no ROS
