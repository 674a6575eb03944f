"""The example skills' own behaviour on bad input and at their end, without ROS: each runs in a task of the real
skill engine on the real world model core (``skiros2_skill/test/lib/local_wmi.py``), with the spatial reasoner's
data codes. The end-to-end runs under roslaunch are in ``test/integration``."""

import os
import sys

import pytest

_SKILL_TEST_LIB = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "skiros2_skill",
                               "test", "lib")
if _SKILL_TEST_LIB not in sys.path:
    sys.path.insert(0, os.path.normpath(_SKILL_TEST_LIB))

from local_wmi import LocalWorldModelInterface  # noqa: E402

from skiros2_common.core.abstract_skill import State  # noqa: E402
from skiros2_common.core.params import Param, ParamTypes  # noqa: E402
from skiros2_common.core.world_element import Element, set_reasoner_packages_source  # noqa: E402
from skiros2_skill.core.instanciator import SkillInstanciator  # noqa: E402
from skiros2_skill.core.skill import Root, SkillWrapper  # noqa: E402
from skiros2_skill.core.task import Task  # noqa: E402

SKILLS = ["pose_generator", "pose_circle_mover", "pose_follower_one_axis", "pose_follower_two_axis",
          "trajectory_generator", "trajectory_consumer", "trajectory_coordinator"]


@pytest.fixture(scope="module", autouse=True)
def spatial_reasoner():
    set_reasoner_packages_source(lambda: ["skiros2_std_reasoners"])
    yield
    set_reasoner_packages_source(None)


@pytest.fixture
def world():
    wmi = LocalWorldModelInterface()
    robot = wmi.add("cora:Robot", "test_robot", {"skiros:SkillMgr": "test_robot"})
    instanciator = SkillInstanciator(wmi)
    instanciator.load_library("skiros2_examples")
    instances = {name: instanciator.add_instance(name) for name in SKILLS}
    assert None not in instances.values(), instances
    return wmi, instanciator, robot, instances


def _task(world, stype, label, **params):
    wmi, instanciator, robot, _ = world
    node = SkillWrapper("skiros:" + stype, label, instanciator)
    for key, value in params.items():
        node.specifyParamDefault(key, value)
    root = Root("root", wmi)
    root.addChild(node)
    return Task(root, wmi, instanciator, blackboard={"Robot": Param("Robot", "", robot, ParamTypes.Inferred)})


def _pose(world, xyz):
    wmi = world[0]
    pose = Element("skiros:TransformationPose")
    pose.setData(":Position", list(xyz))
    pose.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    return wmi.add_element(pose)


def _poses(world):
    return world[0].resolve_elements(Element("skiros:TransformationPose"))


def _run(task, ticks=50):
    for _ in range(ticks):
        task.tick()
        if task.finished:
            return task.state
    return task.state


def test_the_circle_mover_refuses_an_unknown_direction(world):
    pose = _pose(world, (1.0, 0.0, 0.0))
    task = _task(world, "PoseMover", "pose_circle_mover", Pose=pose, Direction=5)
    assert _run(task) == State.Failure
    assert "wrong direction 5" in task.message, task.message


@pytest.mark.parametrize(("stype", "label", "axes"), [
    ("PoseFollowerOneAxis", "pose_follower_one_axis", {"Axis": 3.0}),
    ("PoseFollowerTwoAxis", "pose_follower_two_axis", {"Axis1": 0.0, "Axis2": -1.0}),
])
def test_a_follower_refuses_an_unknown_axis_and_leaves_the_pose(world, stype, label, axes):
    leader, follower = _pose(world, (0.0, 0.0, 0.0)), _pose(world, (1.0, 1.0, 1.0))
    task = _task(world, stype, label, Pose=leader, Pose2=follower, **axes)
    assert _run(task) == State.Failure
    assert "must be 0, 1 or 2" in task.message, task.message
    assert world[0].get_element(follower.id).getData(":Position") == [1.0, 1.0, 1.0]


def test_the_generator_adds_a_pose_once(world):
    task = _task(world, "PoseGenerator", "pose_generator", x=0.5, y=0.0, z=0.25)
    assert _run(task) == State.Success
    (added,) = _poses(world)
    assert added.getData(":Position") == [0.5, 0.0, 0.25]
    again = _task(world, "PoseGenerator", "pose_generator", Pose=added, x=9.0, y=9.0, z=9.0)
    assert _run(again) == State.Success
    assert [p.id for p in _poses(world)] == [added.id]       # given a pose, it adds none and moves none
    assert world[0].get_element(added.id).getData(":Position") == [0.5, 0.0, 0.25]


def test_a_preempted_coordinator_stops_the_planning_worker(world):
    generator = world[3]["trajectory_generator"]
    generator.period = 60.0                                    # a slow planner: only a stop ends it in time
    task = _task(world, "TrajectoryCoordinator", "trajectory_coordinator")
    task.tick()
    assert task.state == State.Running
    worker = generator._worker
    assert worker.is_alive()                                   # planning the second trajectory
    task.preempt()
    assert _run(task) == State.Failure
    worker.join(5.0)
    assert not worker.is_alive(), "the generator's worker thread still runs after the preempt"
