"""The simulation core on real pybullet (DIRECT): the generated URDF, the motions, grasps, force limit, reset.

One simulation of the example world per module; each test starts from its reset.
"""

import math
import os

import pytest

from skiros2_common.core import geometry as geo
from skiros2_examples.sim.core import motions
from skiros2_examples.sim.core.arm_ik import CARRY
from skiros2_examples.sim.core.robot_urdf import mobile_panda_urdf
from skiros2_examples.sim.core.world import load_world

WORLD = os.path.join(os.path.dirname(__file__), "..", "..", "worlds", "pick_place.yaml")
DOWN = (1.0, 0.0, 0.0, 0.0)   # the tool pointing down
ROBOT = "mobile_panda"


@pytest.fixture(scope="module")
def module_sim():
    from skiros2_examples.sim.core.simulation import Simulation

    sim = Simulation(load_world(WORLD))
    yield sim
    sim.close()


@pytest.fixture
def sim(module_sim):
    module_sim.reset()
    return module_sim


def run(sim, motion, limit=20.0):
    """Starts a motion and steps until it ends (at most ``limit`` simulated seconds)."""
    sim.start(ROBOT, motion)
    t0 = sim.time
    while not motion.done:
        assert sim.time - t0 < limit, f"{type(motion).__name__} still {motion.status} after {limit} s"
        sim.step()
    return motion


def down(yaw):
    return geo.q_multiply(geo.quaternion_from_euler(0.0, 0.0, yaw), DOWN)


def at_workstation_a(sim):
    robot = sim.robots[ROBOT]
    assert run(sim, motions.BaseMotion(robot, (-0.3, 0.45, math.pi / 2))).status == motions.SUCCEEDED
    return robot


def grasp_the_cube(sim):
    robot = at_workstation_a(sim)
    (x, y, z), q = sim.pose("cube_red")
    yaw = geo.euler_from_quaternion(q)[2]
    assert run(sim, motions.ArmLineMotion(robot, ((x, y, z + 0.1), down(yaw)), speed=0.25)).status == "succeeded"
    assert run(sim, motions.ArmLineMotion(robot, ((x, y, z), down(yaw)), speed=0.05)).status == "succeeded"
    close = run(sim, motions.GripperMotion(robot, sim.grasps, 0.0, 40.0))
    assert close.status == motions.SUCCEEDED and close.result[3] == "cube_red", close.message
    return robot


def test_the_urdf_has_prefixed_names_and_absolute_mesh_paths():
    urdf = mobile_panda_urdf("r2/", "r2")
    assert '<link name="r2/panda_link0"' in urdf and '<joint name="r2/base_yaw"' in urdf
    assert '<link name="map"' in urdf and "package://" not in urdf
    meshes = [part.split('"')[0] for part in urdf.split('filename="file://')[1:]]
    assert meshes and all(os.path.isfile(m) for m in meshes)


def test_the_base_drives_to_a_pose(sim):
    robot = sim.robots[ROBOT]
    motion = run(sim, motions.BaseMotion(robot, (1.0, -0.5, 2.0)))
    assert motion.status == motions.SUCCEEDED, motion.message
    x, y, yaw = robot.base_pose()
    assert math.hypot(x - 1.0, y + 0.5) < 0.01 and abs(yaw - 2.0) < 0.02


def test_the_arm_reaches_a_pose_within_5_mm(sim):
    robot = at_workstation_a(sim)
    target = ((-0.2, 1.0, 0.8), down(0.4))
    motion = run(sim, motions.ArmLineMotion(robot, target, speed=0.2))
    assert motion.status == motions.SUCCEEDED, motion.message
    position, orientation = robot.tool_pose()
    assert math.dist(position, target[0]) < 0.005
    assert geo.q_angle(geo.q_multiply(geo.q_conjugate(orientation), target[1])) < 0.02


def test_an_unreachable_pose_aborts_without_moving(sim):
    robot = sim.robots[ROBOT]
    before = robot.arm_positions()
    motion = run(sim, motions.ArmLineMotion(robot, ((3.0, 0.0, 0.5), DOWN)))
    assert motion.status == motions.ABORTED and "unreachable" in motion.message
    sim.run(0.2)
    assert max(abs(a - b) for a, b in zip(before, robot.arm_positions(), strict=True)) < 1e-3


def test_joint_targets_outside_the_limits_are_refused(sim):
    robot = sim.robots[ROBOT]
    motion = run(sim, motions.JointMotion(robot, [0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0]))
    assert motion.status == motions.ABORTED and "panda_joint4" in motion.message
    assert run(sim, motions.JointMotion(robot, CARRY)).status == motions.SUCCEEDED


def test_a_grasped_cube_stays_in_the_hand_through_a_drive_and_is_released_by_opening(sim):
    robot = grasp_the_cube(sim)
    held = geo.relative(robot.tool_pose(), sim.pose("cube_red"))
    assert run(sim, motions.ArmLineMotion(robot, ((-0.3, 0.9, 0.85), down(0.0)), speed=0.2)).status == "succeeded"
    assert run(sim, motions.JointMotion(robot, CARRY)).status == motions.SUCCEEDED
    assert run(sim, motions.BaseMotion(robot, (-0.3, -0.45, -math.pi / 2))).status == motions.SUCCEEDED
    after = geo.relative(robot.tool_pose(), sim.pose("cube_red"))
    assert math.dist(held[0], after[0]) < 0.005, (held, after)
    assert sim.pose("cube_red")[0][1] < -0.5          # it came along to the other side
    opened = run(sim, motions.GripperMotion(robot, sim.grasps, 0.08))
    assert opened.status == motions.SUCCEEDED and opened.result[3] == ""
    (x, y, z), q = robot.tool_pose()
    assert run(sim, motions.ArmLineMotion(robot, ((x, y, z + 0.1), q), speed=0.2)).status == "succeeded"
    assert math.dist(robot.tool_pose()[0], sim.pose("cube_red")[0]) > 0.08   # released: it stayed behind


def test_closing_on_nothing_holds_nothing(sim):
    robot = sim.robots[ROBOT]
    motion = run(sim, motions.GripperMotion(robot, sim.grasps, 0.0))
    assert motion.status == motions.SUCCEEDED and motion.result[3] == "" and "nothing" in motion.message


def test_the_arm_stops_above_the_hard_force_limit(sim):
    robot = at_workstation_a(sim)
    (x, y, _), _ = sim.pose("tray_a")
    assert run(sim, motions.ArmLineMotion(robot, ((x + 0.06, y, 0.75), DOWN), speed=0.2)).status == "succeeded"
    robot.wrench.zero()
    sim.step()
    push = run(sim, motions.ArmLineMotion(robot, ((x + 0.06, y, 0.55), DOWN), speed=0.05, hard_force_limit=30.0))
    assert push.status == motions.ABORTED and "hard limit" in push.message, push.message
    stopped = robot.arm_positions()
    sim.run(0.5)
    assert max(abs(a - b) for a, b in zip(stopped, robot.arm_positions(), strict=True)) < 0.01
    assert robot.tool_pose()[0][2] > 0.6              # it did not go through the table


def test_cancel_stops_a_motion_where_it_is(sim):
    robot = sim.robots[ROBOT]
    motion = sim.start(ROBOT, motions.BaseMotion(robot, (2.0, 0.0, 0.0)))
    sim.run(1.0)
    motion.cancel()
    sim.step()
    assert motion.status == motions.CANCELLED
    x = robot.base_pose()[0]
    sim.run(1.0)
    assert 0.05 < x < 1.9 and abs(robot.base_pose()[0] - x) < 0.02


def test_a_newer_motion_replaces_the_running_one(sim):
    robot = sim.robots[ROBOT]
    first = sim.start(ROBOT, motions.BaseMotion(robot, (2.0, 0.0, 0.0)))
    sim.run(0.5)
    second = run(sim, motions.BaseMotion(robot, (0.0, 0.5, 0.0)))
    assert first.status == motions.CANCELLED and "replaced" in first.message
    assert second.status == motions.SUCCEEDED


def test_reset_and_set_pose(sim):
    start = sim.pose("cube_red")
    sim.set_pose("cube_red", ((0.5, 0.0, 0.2), (0.0, 0.0, 0.0, 1.0)))
    sim.run(1.0)
    assert sim.pose("cube_red")[0][2] < 0.05 and sim.object_at_rest("cube_red")
    with pytest.raises(KeyError, match="no object or obstacle 'tray_a'"):
        sim.set_pose("tray_a", ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
    with pytest.raises(ValueError, match="not finite"):
        sim.set_pose("cube_red", ((math.nan, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
    sim.reset()
    assert math.dist(sim.pose("cube_red")[0], start[0]) < 1e-6


def test_a_held_object_cannot_be_moved_away(sim):
    grasp_the_cube(sim)
    with pytest.raises(ValueError, match="held by mobile_panda"):
        sim.set_pose("cube_red", ((0.5, 0.0, 0.2), (0.0, 0.0, 0.0, 1.0)))


def test_unknown_obstacles_are_refused():
    from skiros2_examples.sim.core.simulation import Simulation

    with pytest.raises(ValueError, match="no obstacle wall"):
        Simulation(load_world(WORLD), enabled_obstacles=["wall"])


def test_the_window_without_a_display_is_refused_with_a_message(monkeypatch):
    from skiros2_examples.sim.core.simulation import Simulation

    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ValueError, match="needs a display"):
        Simulation(load_world(WORLD), gui=True)


def test_the_scene_picture_shows_something(sim):
    image = sim.camera_image(160, 100)
    assert image.shape == (100, 160, 3) and image.std() > 10
