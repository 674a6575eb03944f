"""``rosrun skiros2_task plan``: prints the plan of a goal without executing it, saves the request, exit codes."""

import json
import os
import subprocess

import pytest


@pytest.fixture(scope="module")
def system(ros_node, tm_helpers, tmp_path_factory):
    nodes = tm_helpers.start_system(ros_node, str(tmp_path_factory.mktemp("plan_cli")))
    yield nodes
    nodes.stop()


@pytest.fixture(scope="module")
def scene(system, tm_helpers):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return tm_helpers.build_scene(WorldModelInterface("test_plan_cli"), n_products=1)


def plan(system, *args, timeout=120):
    env = dict(system.master.env)
    env["PYTHONPATH"] = os.environ.get("PYTHONPATH", "")
    return subprocess.run(["rosrun", "skiros2_task", "plan", *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


def _folder(last_line):
    return last_line.rsplit("request files in ", 1)[1].strip()


def test_plan_prints_the_steps_and_executes_nothing(system, scene):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    starter = scene.products[0]
    out = plan(system, f"(skiros:contain {scene.target_box.id} {starter.id})", "--dir", system.tm_dir)
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.strip().splitlines()
    assert [line.split()[1] for line in lines[:-1]] == ["pick_fake", "place_fake"], out.stdout
    assert "/test_robot" in lines[0] and f"Object={starter.id}" in lines[0] and f"Container={scene.start_box.id}" in lines[0]
    assert lines[-1].startswith("plan: 2 steps (pyperplan"), lines[-1]
    folder = _folder(lines[-1])
    assert os.path.dirname(folder) == os.path.join(system.tm_dir, "requests")
    for name in ("goal.txt", "domain.pddl", "p01.pddl", "plan.txt"):
        assert os.path.isfile(os.path.join(folder, name)), os.listdir(folder)
    assert "[plan] planning (pyperplan" in out.stderr  # progress of the phases
    wmi = WorldModelInterface("test_plan_cli_check")
    assert wmi.get_relations(scene.start_box.id, "skiros:contain", starter.id), "plan executed something"


def test_plan_for_one_robot_and_as_json(system, scene):
    goal = f"(skiros:contain {scene.target_box.id} {scene.products[0].id})"
    out = plan(system, goal, "--robot", "/test_robot", "--json", "--dir", system.tm_dir)
    assert out.returncode == 0, out.stdout + out.stderr
    body = out.stdout[: out.stdout.rindex("\nplan: ")]
    task = json.loads(body)
    assert [c["name"] for c in task["children"]] == ["pick_fake", "place_fake"]
    assert task["request_dir"] == _folder(out.stdout.strip().splitlines()[-1])
    out = plan(system, goal, "--robot", scene.robot.id, "--dir", system.tm_dir)  # the robot's element id
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("args, code, text", [
    (("(not (skiros:hasA {arm} {gripper}))",), 1, "plan: FAILED (unsolvable)"),
    (("(skiros:contain {box}",), 1, "plan: FAILED (goal)"),
    (("(skiros:contain {start} {product})",), 0, "the goal already holds"),
    (("(skiros:contain {box} {product})", "--robot", "/nobody"), 2, "no skill manager of robot '/nobody'"),
    (("(skiros:contain {box} {product})", "--planner", "nosuch"), 1, "Unknown planner 'nosuch'"),
], ids=["unsolvable", "malformed", "holds", "unknown_robot", "unknown_planner"])
def test_plan_exit_codes_say_what_happened(system, scene, args, code, text):
    names = {"arm": scene.arm.id, "gripper": scene.gripper.id, "box": scene.target_box.id,
             "start": scene.start_box.id, "product": scene.products[0].id}
    out = plan(system, *[a.format(**names) for a in args], "--dir", system.tm_dir)
    assert out.returncode == code, out.stdout + out.stderr
    assert text in out.stdout + out.stderr, out.stdout + out.stderr
