"""The world model's files of the simulator examples agree with the world files: each scene is what
``world_to_scene`` makes of its world, and the robots' templates start where the world files put them."""

import math
import os

import pytest
from rdflib import Graph, Namespace, URIRef
from rdflib.compare import isomorphic

from skiros2_common.core import geometry as geo
from skiros2_examples.sim.core.scene_turtle import scene_from_world, scene_ids
from skiros2_examples.sim.core.world import load_world

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "..", "..")
SKIROS = Namespace("http://rvmi.aau.dk/ontologies/skiros.owl#")
SCENES = {"pick_place.yaml": "pick_place_scene.turtle", "two_robots.yaml": "two_robots_scene.turtle"}


def world(name):
    return load_world(os.path.join(PACKAGE, "worlds", name))


@pytest.mark.parametrize("world_file, scene_file", sorted(SCENES.items()))
def test_the_scene_file_is_the_scene_of_its_world(world_file, scene_file):
    committed = Graph().parse(os.path.join(PACKAGE, "owl", "sim", scene_file), format="turtle")
    generated = Graph().parse(data=scene_from_world(world(world_file)), format="turtle")
    assert isomorphic(committed, generated), f"regenerate it: rosrun skiros2_examples world_to_scene {world_file}"


def _value(graph, subject, prop):
    return float(graph.value(subject, SKIROS[prop]))


def _pose(graph, subject):
    return ((tuple(_value(graph, subject, f"Position{a}") for a in "XYZ")),
            tuple(_value(graph, subject, f"Orientation{a}") for a in "XYZW"))


def test_scene_poses_compose_to_the_world_files_poses():
    w = world("pick_place.yaml")
    graph = Graph().parse(data=scene_from_world(w), format="turtle")
    ids = scene_ids(w)
    for name, eid in ids.items():
        subject = URIRef(SKIROS + eid.split(":", 1)[1])
        pose = _pose(graph, subject)
        base = str(graph.value(subject, SKIROS.BaseFrameId))
        while base != "map":
            parent = URIRef(SKIROS + base.split(":", 1)[1])
            pose = geo.compose(_pose(graph, parent), pose)
            base = str(graph.value(parent, SKIROS.BaseFrameId))
        if name.endswith("_approach"):
            expected = w.find(name[: -len("_approach")]).approach.pose()
        else:
            expected = w.pose_in_map(name)
            assert str(graph.value(subject, SKIROS.PerceptionFrameId)) == name
        assert math.dist(pose[0], expected[0]) < 1e-6 and geo.q_angle(geo.q_multiply(geo.q_conjugate(pose[1]),
                                                                                    expected[1])) < 1e-5, name


def test_the_robot_templates_start_where_the_world_files_put_the_robots():
    graph = Graph().parse(os.path.join(PACKAGE, "owl", "sim", "sim_robots.ttl"), format="turtle")
    robots = {}
    for name in sorted(os.listdir(os.path.join(PACKAGE, "worlds"))):
        for robot in world(name).robots:
            robots[robot.name] = robot.start
    assert robots
    for name, start in robots.items():
        template = SKIROS[name]
        assert graph.value(template, SKIROS.SkillMgr) is not None, f"no template skiros:{name}"
        home = graph.value(template, SKIROS.hasStartLocation)
        (x, y, _), q = _pose(graph, home)
        assert math.dist((x, y), (start.x, start.y)) < 1e-6
        assert abs(geo.euler_from_quaternion(q)[2] - start.yaw) < 1e-5
        assert str(graph.value(template, SKIROS.LinkedToFrameId)) == f"{name}/base_link"
