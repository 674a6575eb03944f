"""Unit tests (no ROS master) of the interactive markers the marker server builds from elements."""

import math

import pytest
from visualization_msgs.msg import InteractiveMarkerControl, Marker

from skiros2_common.core.world_element import Element
from skiros2_world_model.ros.marker_server import element_pose, element_size, make_marker


def element(**props):
    e = Element("skiros:Product", "cup", "skiros:Product-4")
    for k, v in props.items():
        e.setProperty(f"skiros:{k}", v)
    return e


def test_element_pose_needs_position_and_frame():
    assert element_pose(element()) is None
    assert element_pose(element(PositionX=1.0, PositionY=2.0, PositionZ=3.0)) is None      # no BaseFrameId
    e = element(PositionX=1.0, PositionY=2.0, PositionZ=3.0, BaseFrameId="table")
    assert element_pose(e) == ("table", (1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0))           # identity orientation
    e.setProperty("skiros:OrientationZ", 2.0)
    e.setProperty("skiros:OrientationW", 0.0)
    e.setProperty("skiros:OrientationX", 0.0)
    e.setProperty("skiros:OrientationY", 0.0)
    assert element_pose(e)[2] == (0.0, 0.0, 1.0, 0.0)                                    # normalized
    e.setProperty("skiros:PositionX", float("nan"))
    assert element_pose(e) is None


def test_element_size_defaults():
    assert element_size(element()) == (0.1, 0.1, 0.1)
    assert element_size(element(SizeX=0.5, SizeY=-1.0, SizeZ=0.2), default=0.3) == (0.5, 0.3, 0.2)


def test_make_marker():
    assert make_marker(element()) is None
    e = element(PositionX=1.0, PositionY=0.0, PositionZ=0.5, BaseFrameId="map", SizeX=0.4, SizeY=0.2, SizeZ=0.1)
    m = make_marker(e)
    assert (m.name, m.description, m.header.frame_id) == ("skiros:Product-4", "cup", "map")
    assert m.header.stamp.is_zero()         # the server then applies feedback in the marker's own frame
    assert m.scale == pytest.approx(0.6)
    box = m.controls[0]
    assert box.interaction_mode == InteractiveMarkerControl.NONE and box.always_visible
    assert box.markers[0].type == Marker.CUBE
    assert (box.markers[0].scale.x, box.markers[0].scale.y, box.markers[0].scale.z) == (0.4, 0.2, 0.1)
    modes = [c.interaction_mode for c in m.controls[1:]]
    assert modes.count(InteractiveMarkerControl.MOVE_AXIS) == 3
    assert modes.count(InteractiveMarkerControl.ROTATE_AXIS) == 3
    for c in m.controls[1:]:
        o = c.orientation
        assert math.isclose(o.x ** 2 + o.y ** 2 + o.z ** 2 + o.w ** 2, 1.0)
    axes = {(round(c.orientation.x, 3), round(c.orientation.y, 3), round(c.orientation.z, 3)) for c in m.controls[1:]}
    assert len(axes) == 3
