"""Unit tests of the ROS-free spatial math (skiros2_std_reasoners.spatial_relations)."""

import itertools
import math
import random

import numpy as np
import pytest

from skiros2_std_reasoners import spatial_relations as sr


def matrix(q):
    """Rotation matrix of a unit quaternion (x, y, z, w), written independently of the module."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll): tf's static-axes sxyz convention."""
    cr, sr_, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                               math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr_], [0, sr_, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def random_q(rng):
    return sr.q_normalize([rng.uniform(-1, 1) for _ in range(4)])


# --- the relation list ------------------------------------------------------------------------------

def test_relation_list_is_complete_and_well_formed():
    rels = sr.SPATIAL_RELATIONS
    assert len(rels) == 13 * 3 + 2 == len(set(rels))
    for axis in "XYZ":
        assert {f":{c}{axis}" for c in sr.ALLEN_CODES} <= set(rels)
    assert ":eqZ" in rels and ":pA" in rels and ":eqA" in rels
    assert ":eqZ:pA" not in rels  # the original's missing comma
    assert all(r.count(":") == 1 for r in rels)


# --- Allen intervals ------------------------------------------------------------------------------

@pytest.mark.parametrize("a, b, code, metric", [
    ((0, 1), (2, 3), "p", 1.0),
    ((2, 3), (0, 1), "pi", 1.0),
    ((0, 1), (1, 2), "m", 0.0),
    ((1, 2), (0, 1), "mi", 0.0),
    ((0, 2), (1, 3), "o", 1.0),
    ((1, 3), (0, 2), "oi", 1.0),
    ((0, 1), (0, 2), "s", 1.0),
    ((0, 2), (0, 1), "si", 1.0),
    ((1, 2), (0, 3), "d", 1.0),
    ((0, 3), (1, 2), "di", 1.0),
    ((1, 2), (0, 2), "f", 1.0),
    ((0, 2), (1, 2), "fi", 1.0),
    ((0, 2), (0, 2), "eq", 2.0),
])
def test_allen_relations(a, b, code, metric):
    got, m = sr.allen_relation(a, b)
    assert got == code
    assert m == pytest.approx(metric)


def test_allen_relations_are_exhaustive_and_converse():
    """Every pair of intervals gets exactly one relation, and swapping the intervals gives its converse."""
    converse = {"p": "pi", "m": "mi", "o": "oi", "s": "si", "d": "di", "f": "fi", "eq": "eq"}
    converse.update({v: k for k, v in converse.items()})
    ends = [0.0, 1.0, 2.0, 3.0]
    seen = set()
    for a0, a1, b0, b1 in itertools.product(ends, repeat=4):
        if a0 >= a1 or b0 >= b1:
            continue
        code, _ = sr.allen_relation((a0, a1), (b0, b1))
        back, _ = sr.allen_relation((b0, b1), (a0, a1))
        assert back == converse[code]
        seen.add(code)
    assert seen == set(sr.ALLEN_CODES)


def test_allen_equality_tolerance():
    assert sr.allen_relation((0, 1), (1.0005, 2))[0] == "m"      # within 1 mm
    assert sr.allen_relation((0, 1), (1.002, 2))[0] == "p"       # beyond 1 mm
    assert sr.allen_relation((0, 1000.0), (0, 1000.0009))[0] == "eq"
    assert sr.allen_relation((0, 1), (0, 1), abs_tol=0.0, rel_tol=0.0)[0] == "eq"


# --- quaternions and transforms -------------------------------------------------------------------

def test_euler_round_trip_matches_rotation_matrices():
    rng = random.Random(4)
    for _ in range(200):
        rpy = (rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5), rng.uniform(-math.pi, math.pi))
        q = sr.quaternion_from_euler(*rpy)
        assert sum(c * c for c in q) == pytest.approx(1.0)
        assert np.allclose(matrix(q), rpy_matrix(*rpy), atol=1e-9)
        back = sr.euler_from_quaternion(q)
        assert np.allclose(rpy_matrix(*back), rpy_matrix(*rpy), atol=1e-9)


def test_known_euler_values():
    q = sr.quaternion_from_euler(0, 0, math.pi / 2)
    assert q == pytest.approx((0, 0, math.sqrt(0.5), math.sqrt(0.5)))
    assert sr.euler_from_quaternion((0, 0, 0, 1)) == pytest.approx((0, 0, 0))
    assert sr.quaternion_from_euler(math.pi, 0, 0) == pytest.approx((1, 0, 0, 0), abs=1e-12)


def test_rotate_multiply_compose_invert():
    rng = random.Random(7)
    for _ in range(100):
        qa, qb = random_q(rng), random_q(rng)
        v = [rng.uniform(-2, 2) for _ in range(3)]
        assert np.allclose(sr.q_rotate(qa, v), matrix(qa) @ v)
        assert np.allclose(matrix(sr.q_multiply(qa, qb)), matrix(qa) @ matrix(qb))
        a = (tuple(rng.uniform(-1, 1) for _ in range(3)), qa)
        b = (tuple(rng.uniform(-1, 1) for _ in range(3)), qb)
        ab = sr.compose(a, b)
        # x_A = Ra (Rb x + pb) + pa
        assert np.allclose(sr.q_rotate(ab[1], v) + np.array(ab[0]),
                           matrix(qa) @ (matrix(qb) @ v + b[0]) + a[0])
        ident = sr.compose(a, sr.invert(a))
        assert np.allclose(ident[0], 0, atol=1e-12)
        assert sr.q_angle(ident[1]) == pytest.approx(0, abs=1e-6)
        rel = sr.relative(a, ab)
        assert np.allclose(rel[0], b[0]) and sr.poses_close(rel, b, 1e-9, 1e-9)


def test_angle_and_pose_comparison():
    assert sr.q_angle(sr.quaternion_from_euler(0, 0, 0.3)) == pytest.approx(0.3)
    assert sr.q_angle((0, 0, 0, -1)) == pytest.approx(0)        # -q is the same rotation
    p = ((1, 2, 3), (0, 0, 0, 1))
    assert sr.poses_close(p, ((1, 2, 3 + 5e-7), (0, 0, 0, 1)))
    assert not sr.poses_close(p, ((1, 2, 3 + 5e-6), (0, 0, 0, 1)))
    assert sr.poses_close(p, ((1, 2, 3), (0, 0, 0, -1)))
    assert not sr.poses_close(p, ((1, 2, 3), (0, 0, 2e-5, 1)))
    with pytest.raises(ValueError):
        sr.q_normalize((0, 0, 0, 0))
    assert sr.is_finite([1.0, 2]) and not sr.is_finite([1.0, None]) and not sr.is_finite([math.nan])


# --- boxes --------------------------------------------------------------------------------------------

def test_box_on_a_table():
    table = (1.0, 1.0, 0.1)
    # a 0.2 m cube standing on the table, off-centre in x
    rels = sr.box_relations(table, (0.2, 0.0, 0.15), (0.2, 0.2, 0.2))
    assert rels == [":diX", ":diY", ":mZ", ":eqA"]
    far = sr.box_relations(table, (3.0, -3.0, 0.15), (0.2, 0.2, 0.2), sr.quaternion_from_euler(0, 0, 1.0),
                           with_metrics=True)
    assert [r for r, _ in far] == [":pX", ":piY", ":mZ", ":pA"]
    assert far[0][1] == pytest.approx(2.4) and far[1][1] == pytest.approx(2.4)
    assert far[3][1] == pytest.approx(1.0)


def test_box_orientation_tolerance_and_sizes():
    small_turn = sr.quaternion_from_euler(0, 0, 0.04)
    assert sr.box_relations((1, 1, 1), (0, 0, 0), (1, 1, 1), small_turn) == [":eqX", ":eqY", ":eqZ", ":eqA"]
    assert sr.size_or_zero([None, 1, 2]) == (0.0, 1.0, 2.0)
