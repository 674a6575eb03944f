"""The task manager node on a real system (world model, skill manager with the original planning example's
pick_fake/place_fake, task manager; each a child process): AssignTask answers, and the task_plan skill."""

import os

import pytest


@pytest.fixture(scope="module")
def system(ros_node, tm_helpers, tmp_path_factory):
    nodes = tm_helpers.start_system(ros_node, str(tmp_path_factory.mktemp("tm_system")))
    yield nodes
    nodes.stop()


@pytest.fixture(scope="module")
def wmi(system):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_task_manager_node")


@pytest.fixture(scope="module")
def scene(system, wmi, tm_helpers):
    return tm_helpers.build_scene(wmi, n_products=1)


def test_a_goal_gets_a_task_naming_the_planned_skills_and_elements(system, scene, tm_helpers):
    from actionlib_msgs.msg import GoalStatus

    from skiros2_skill.ros.utils import deserialize_skill

    starter = scene.products[0]
    goal = f"(skiros:contain {scene.target_box.id} {starter.id})"
    state, result = tm_helpers.assign(system.client, goal)
    assert state == GoalStatus.SUCCEEDED, (result, system.output("tm")[-3000:])
    assert result.progress_code == 3, result.progress_message
    tree = deserialize_skill(result.progress_message)
    assert (tree.type, tree.name) == ("Processor", "Sequential")
    assert [c.name for c in tree.children] == ["pick_fake", "place_fake"]
    pick, place = tree.children
    assert pick.ph["Object"].value.id == starter.id
    assert pick.ph["Container"].value.id == scene.start_box.id
    assert pick.ph["Arm"].value.id == scene.arm.id
    assert pick.ph["Gripper"].value.id == scene.gripper.id
    assert place.ph["PlacingLocation"].value.id == scene.target_box.id
    assert place.ph["Object"].value.id == starter.id
    assert pick.manager.lstrip("/") == "test_robot"
    out = system.output("tm")
    assert "plan found with 2 steps" in out, out[-3000:]
    assert "request files: " + system.tm_dir in out, out[-3000:]


def _request_dir(result):
    import json
    import re

    if result.progress_code == 3:
        return json.loads(result.progress_message)["request_dir"]
    found = re.search(r"\(request files in (.+)\)$", result.progress_message)
    assert found, result.progress_message
    return found.group(1)


def test_each_request_is_saved_under_the_workspace_with_its_path_in_the_result(system, scene, tm_helpers):
    import os

    goals = {"plan": f"(skiros:contain {scene.target_box.id} {scene.products[0].id})",
             "holds": f"(skiros:contain {scene.start_box.id} {scene.products[0].id})",
             "unsolvable": f"(not (skiros:hasA {scene.arm.id} {scene.gripper.id}))",
             "malformed": "(skiros:contain a"}
    folders = {}
    for what, goal in goals.items():
        _state, result = tm_helpers.assign(system.client, goal)
        folders[what] = folder = _request_dir(result)
        assert os.path.dirname(folder) == os.path.join(system.tm_dir, "requests"), folder
        with open(os.path.join(folder, "goal.txt")) as f:
            assert f.readline().strip() == goal
    assert len(set(folders.values())) == len(goals)  # one folder per request
    with open(os.path.join(folders["plan"], "domain.pddl")) as f:
        assert "(:action pick_fake" in f.read()
    with open(os.path.join(folders["plan"], "plan.txt")) as f:
        assert [line.split()[0] for line in f] == ["(pick_fake", "(place_fake"]
    assert os.path.isfile(os.path.join(folders["holds"], "p01.pddl"))
    with open(os.path.join(folders["unsolvable"], "result.txt")) as f:
        assert f.read().startswith("failed (unsolvable)")
    with open(os.path.join(folders["malformed"], "result.txt")) as f:
        assert f.read().startswith("failed (goal)")
    assert not os.path.exists(os.path.join(folders["malformed"], "domain.pddl"))
    assert os.path.realpath(os.path.join(system.tm_dir, "latest")) == folders["malformed"]


@pytest.mark.parametrize("make_goal, reason", [
    (lambda scene: f"(not (skiros:hasA {scene.arm.id} {scene.gripper.id}))", "unsolvable"),  # no skill removes hasA
    (lambda scene: f"(skiros:contain {scene.target_box.id}", "invalid goal"),                 # malformed
], ids=["b_unsolvable", "c_malformed"])
def test_a_refused_goal_fails_with_the_reason_and_the_goal(system, scene, tm_helpers, make_goal, reason):
    from actionlib_msgs.msg import GoalStatus

    goal = make_goal(scene)
    state, result = tm_helpers.assign(system.client, goal)
    assert state == GoalStatus.ABORTED
    assert result.progress_code == 1
    assert reason in result.progress_message and goal in result.progress_message, result.progress_message


def test_c_an_unknown_element_fails_naming_it(system, scene, tm_helpers):
    goal = f"(skiros:contain {scene.target_box.id} skiros:NoSuchThing-999)"
    state, result = tm_helpers.assign(system.client, goal)
    assert result.progress_code == 1
    assert "skiros:NoSuchThing-999" in result.progress_message, result.progress_message


def test_d_a_goal_already_true_has_no_skills_to_execute(system, scene, tm_helpers):
    from actionlib_msgs.msg import GoalStatus

    goal = f"(skiros:contain {scene.start_box.id} {scene.products[0].id})"
    state, result = tm_helpers.assign(system.client, goal)
    assert state == GoalStatus.SUCCEEDED
    assert result.progress_code == 2 and result.progress_message.startswith("No skills to execute. (request files in ")


def test_task_manager_interface_plan_and_wait(system, scene):
    from skiros2_task.ros.task_manager_interface import TaskManagerInterface

    tm = TaskManagerInterface(author="test")
    done = []
    assert tm.plan(f"(skiros:contain {scene.start_box.id} {scene.products[0].id})",
                   done_cb=lambda status, result: done.append(result))
    result = tm.wait_for_result(30.0)
    assert result.progress_code == 2
    from skiros2_common.testing import wait_for

    assert wait_for(lambda: done, 5.0)
    assert not TaskManagerInterface("/no_such_tm/task_plan", wait=0).plan("(a b)")


def test_f_the_task_plan_skill_plans_and_executes(system, wmi, tm_helpers):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    scene = tm_helpers.build_scene(wmi, n_products=1, prefix="f_")
    starter = scene.products[0]
    smi = SkillManagerInterface(tm_helpers.MANAGER, "test_task_manager_node")
    try:
        skill = smi.get_skill("task_plan")
        assert skill is not None, sorted(smi.get_skill_list(update=True))
        skill.ph.specify("Goal", f"(skiros:contain {scene.target_box.id} {starter.id})")
        tid = smi.execute(skill_list=[skill])
        assert tid >= 0
        end = smi.wait_for_task(tid, 60.0)
        assert end is not None, "task_plan did not end within 60 s:\n" + system.output("test_robot")[-3000:]
        assert end.state == end.SUCCESS, (end.progress_message, system.output("test_robot")[-3000:])
    finally:
        smi.shutdown()
    assert wmi.get_relations(scene.target_box.id, "skiros:contain", starter.id), "the starter is not in the box"
    assert not wmi.get_relations(scene.start_box.id, "skiros:contain", starter.id)


def test_f_task_plan_fails_with_the_planning_failure(system, wmi, tm_helpers, scene):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    smi = SkillManagerInterface(tm_helpers.MANAGER, "test_task_manager_node")
    seen = []
    smi.set_monitor_cb(seen.append)
    try:
        skill = smi.get_skill("task_plan")
        skill.ph.specify("Goal", f"(not (skiros:hasA {scene.arm.id} {scene.gripper.id}))")
        tid = smi.execute(skill_list=[skill])
        end = smi.wait_for_task(tid, 60.0)
        assert end is not None and end.state == end.FAILURE
    finally:
        smi.shutdown()
    nodes = [p for m in seen for p in m.progress if p.task_id == tid and p.label == "task_plan"]
    assert nodes and nodes[-1].progress_code == -101, nodes[-1:]
    assert "unsolvable" in nodes[-1].progress_message, nodes[-1].progress_message


def _fd_installed():
    from skiros2_task.core.planner import fast_downward_driver

    return fast_downward_driver() is not None


@pytest.mark.skipif(not _fd_installed(), reason="up-fast-downward is not installed "
                                                 "(pip install -r skiros2/skiros2/requirements-planners.txt)")
def test_the_planner_parameter_selects_fast_downward(system, scene, tm_helpers):
    from skiros2_skill.ros.utils import deserialize_skill

    client, _tm_dir = tm_helpers.start_task_manager(system, "tm_fd", {"planner": "fast-downward"})
    state, result = tm_helpers.assign(client, f"(skiros:contain {scene.target_box.id} {scene.products[0].id})")
    assert result.progress_code == 3, result.progress_message
    assert [c.name for c in deserialize_skill(result.progress_message).children] == ["pick_fake", "place_fake"]
    assert "planner fast-downward" in system.output("tm_fd")


def test_an_unknown_planner_stops_the_node_at_start_saying_why(system):
    import subprocess

    out = subprocess.run(["rosrun", "skiros2_task", "task_manager_node", "__name:=tm_bad", "_planner:=nosuch"],
                         env=dict(system.master.env, PYTHONPATH=os.environ.get("PYTHONPATH", "")),
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    assert "Unknown planner 'nosuch'" in out.stdout + out.stderr
