"""skiros2_common.core.geometry: element poses and the rigid-transform math that the spatial reasoner, the RViz
markers and the world-model primitives share."""

import math
import random

import pytest

from skiros2_common.core import geometry as geo
from skiros2_common.core.world_element import Element


def _element(position=None, orientation=None, size=None):
    e = Element("skiros:Product", "p")
    for keys, values in (((f"skiros:Position{a}" for a in "XYZ"), position),
                         ((f"skiros:Orientation{a}" for a in "XYZW"), orientation),
                         ((f"skiros:Size{a}" for a in "XYZ"), size)):
        for key, value in zip(keys, values or (), strict=False):
            e.setProperty(key, value, "xsd:double")
    return e


def _random_pose(rng):
    return (tuple(rng.uniform(-3, 3) for _ in range(3)), geo.q_normalize([rng.gauss(0, 1) for _ in range(4)]))


@pytest.mark.parametrize("position, orientation, expected", [
    ((1, 2, 3), (0, 0, 0, 2), ((1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0))),   # normalised
    ((1, 2, 3), None, ((1.0, 2.0, 3.0), geo.IDENTITY_Q)),                  # no orientation: identity
    ((1, 2, 3), (0, 0, 0, 0), ((1.0, 2.0, 3.0), geo.IDENTITY_Q)),          # no direction: identity
    ((1, 2, 3), (0, 0, math.nan, 1), ((1.0, 2.0, 3.0), geo.IDENTITY_Q)),   # not finite: identity
    ((1, math.nan, 3), (0, 0, 0, 1), None),                                # no finite position: no pose
    ((1, 2), (0, 0, 0, 1), None),                                          # a missing coordinate
    (None, (0, 0, 0, 1), None),
])
def test_element_pose(position, orientation, expected):
    assert geo.element_pose(_element(position, orientation)) == expected


def test_set_element_pose_round_trips_and_sets_the_base_frame():
    rng = random.Random(3)
    for _ in range(20):
        pose = _random_pose(rng)
        e = _element()
        geo.set_element_pose(e, pose, "map")
        got = geo.element_pose(e)
        assert geo.poses_close(got, pose, 1e-12, 1e-12) and e.getProperty("skiros:BaseFrameId").value == "map"
    with pytest.raises(ValueError, match="3 values expected"):
        geo.set_floats(_element(), ("skiros:PositionX", "skiros:PositionY", "skiros:PositionZ"), (1.0, 2.0))


def test_compose_invert_relative():
    rng = random.Random(7)
    for _ in range(50):
        a, b = _random_pose(rng), _random_pose(rng)
        assert geo.poses_close(geo.compose(a, geo.invert(a)), geo.IDENTITY, 1e-9, 1e-9)
        assert geo.poses_close(geo.compose(a, geo.relative(a, b)), b, 1e-9, 1e-9)
        v = tuple(rng.uniform(-1, 1) for _ in range(3))
        chained = geo.q_rotate(a[1], geo.q_rotate(b[1], v))
        assert all(abs(x - y) < 1e-9 for x, y in zip(geo.q_rotate(geo.q_multiply(a[1], b[1]), v), chained,
                                                     strict=True))


def test_euler_round_trip_and_known_values():
    assert geo.quaternion_from_euler(0, 0, math.pi / 2) == pytest.approx((0, 0, math.sqrt(0.5), math.sqrt(0.5)))
    rng = random.Random(5)
    for _ in range(50):
        rpy = (rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3))
        assert geo.euler_from_quaternion(geo.quaternion_from_euler(*rpy)) == pytest.approx(rpy, abs=1e-9)


def test_element_size_and_values():
    e = _element(size=(0.1, 0.2))
    assert geo.element_size(e, 0.5) == (0.1, 0.2, 0.5)
    assert geo.element_values(e, ("skiros:SizeX", "skiros:Nope")) == [0.1, None]
