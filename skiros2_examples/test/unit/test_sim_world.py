"""World files: the example worlds load, frames compose, and every kind of mistake is refused with a message."""

import math
import os

import pytest

from skiros2_examples.sim.core.world import WorldError, load_world, parse_world

WORLDS = os.path.join(os.path.dirname(__file__), "..", "..", "worlds")

MINIMAL = """
robots: [{name: r1}]
workstations:
  - name: ws
    model: table
    pose: {x: 1.0, y: 2.0, yaw: 1.5707963}
    approach: {x: 0.0, y: 0.0}
    containers:
      - name: tray
        model: tray
        pose: {x: 0.5}
        objects: [{name: cube, model: cube, pose: {y: 0.1}}]
"""


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(WORLDS) if f.endswith(".yaml")))
def test_the_example_worlds_load(name):
    world = load_world(os.path.join(WORLDS, name))
    assert world.robots and world.workstations and world.objects()


def test_frames_compose_from_workstation_to_object():
    world = parse_world(MINIMAL)
    (x, y, z), _ = world.pose_in_map("ws")
    assert (x, y, z) == pytest.approx((1.0, 2.0, 0.625))           # the table top's centre
    (x, y, z), _ = world.pose_in_map("tray")
    assert (x, y, z) == pytest.approx((1.0, 2.5, 0.625), abs=1e-6)  # yaw 90 degrees: the table's x is map's y
    (x, y, z), _ = world.pose_in_map("cube")
    assert (x, y, z) == pytest.approx((0.9, 2.5, 0.625 + 0.006 + 0.025), abs=1e-6)  # on the tray's floor
    assert world.find("cube").container == "tray" and world.find("tray").workstation == "ws"
    assert [c.name for c in world.containers()] == ["tray"]
    with pytest.raises(KeyError, match="nothing"):
        world.pose_in_map("nothing")


@pytest.mark.parametrize("text, message", [
    ("[1, 2]", "expected a mapping"),
    ("robots: [{name: r}]", "'workstations' is missing"),
    ("robots: []\nworkstations: []", "no robot"),
    ("robots: [{name: r}]\nworkstations: []\nwalls: []", "unknown key"),
    ("robots: [{name: '1r'}]\nworkstations: []", "'name' must be"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: sofa, pose: {}, approach: {}}]",
     "unknown workstation model 'sofa'"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: tray, pose: {}, approach: {}}]",
     "unknown workstation model 'tray'"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {x: .nan}, approach: {}}]",
     "finite number"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {x: '1'}, approach: {}}]",
     "finite number"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {roll: 1}, approach: {}}]",
     "unknown key"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {}}]", "'approach' is missing"),
    ("robots: [{name: r}]\nworkstations: [{name: r, model: table, pose: {}, approach: {}}]", "used twice"),
    ("robots: [{name: r}]\nworkstations: []\nobstacles: [{name: o, size: [1, 0, 1], pose: {}}]",
     "'size' must be positive"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {}, approach: {}, containers: "
     "[{name: c, model: tray, safe: 1}]}]", "'safe' must be true or false"),
    ("robots: [{name: r}]\nworkstations: [{name: w, model: table, pose: {}, approach: {}, containers: "
     "[{name: c, model: tray, pose: {}, objects: [{name: o, model: cube, pose: {}, color: [1, 0]}]}]}]",
     "'color' must be"),
    ("robots: {", "not valid YAML"),
])
def test_mistakes_are_refused_with_what_is_wrong(text, message):
    with pytest.raises(WorldError, match=message):
        parse_world(text, "test.yaml")


def test_a_missing_file_is_a_world_error(tmp_path):
    with pytest.raises(WorldError, match="cannot read the world file"):
        load_world(str(tmp_path / "missing.yaml"))


def test_omitted_values_default_to_the_surface_below():
    world = parse_world(MINIMAL.replace("pose: {y: 0.1}", "pose: {y: 0.1, z: 0.2, yaw: 0.5}"))
    cube = world.find("cube")
    assert (cube.pose.z, cube.pose.yaw) == (0.2, 0.5)
    assert math.isclose(world.find("tray").pose.z, 0.0)
