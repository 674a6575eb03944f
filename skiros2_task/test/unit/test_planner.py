"""The pyperplan back end on real pick-and-place problems, and plan -> task."""

import os
import tempfile

import pytest
from task_test_world import Scene, huge_grounding

from skiros2_skill.ros.utils import SkillHolder, deserialize_skill
from skiros2_task.core.domain import generate_domain
from skiros2_task.core.plan_to_task import TaskError, plan_to_task
from skiros2_task.core.planner import GroundAction, PlanningError, PyperplanPlanner
from skiros2_task.core.problem import generate_problem


def _task(scene, goal):
    return generate_problem(scene.wmi, generate_domain(scene.wmi), goal)


def test_a_pick_and_place_plan_maps_back_to_skills_and_elements(scene, tmp_path):
    robot, arm, gripper, table, box = (e.id for e in (scene.robot, scene.arm, scene.gripper, scene.table, scene.box))
    p0 = scene.products[0].id
    task = _task(scene, f"(skiros:contain {box} {p0})")
    planner = PyperplanPlanner(directory=str(tmp_path / "planner"))
    plan = planner.plan(task)
    assert plan == [GroundAction("pick", (table, p0, arm, gripper, robot)),
                    GroundAction("drive", (table, box, robot)),
                    GroundAction("place", (box, arm, gripper, p0, robot))]
    assert sorted(os.listdir(tmp_path / "planner")) == ["domain.pddl", "p01.pddl"]
    assert planner.last_stats.operators > 0 and planner.last_stats.process > 0

    tree, text = plan_to_task(plan, task, scene.skills)
    assert (tree.manager, tree.type, tree.name) == ("", "Processor", "Sequential")
    assert [(c.manager, c.type, c.name) for c in tree.children] == [
        ("/test_robot", "skiros:Pick", "pick"), ("/test_robot", "skiros:Drive", "drive"),
        ("/test_robot", "skiros:Place", "place")]
    place = tree.children[2]
    assert {k: place.ph[k].value.id for k in place.ph.keys()} == {
        "PlacingLocation": box, "Arm": arm, "Gripper": gripper, "Object": p0, "Robot": robot}
    assert place.ph["Object"].value.label == "product0"
    again = deserialize_skill(text)
    assert again == tree and again.children[0].ph["Container"].value.id == table
    assert scene.skills["place"].ph["Object"].value.id == ""  # the managers' holders are not modified


@pytest.fixture
def temp_root(tmp_path, monkeypatch):
    """The folder where the planner's default temporary folders go (for this test)."""
    root = tmp_path / "tmp"
    root.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(root))
    return root


def test_a_goal_that_already_holds_gives_an_empty_plan(scene, temp_root):
    task = _task(scene, f"(skiros:contain {scene.table.id} {scene.products[0].id})")
    plan = PyperplanPlanner().plan(task)
    assert plan == []
    assert os.listdir(temp_root) == []  # the default temporary folder is removed after a plan
    tree, _ = plan_to_task(plan, task, scene.skills)
    assert tree.children == []


def test_an_unsolvable_goal_raises_a_clear_planning_error(scene, temp_root):
    # nothing can put the robot into a product
    task = _task(scene, f"(skiros:at {scene.robot.id} {scene.box.id}), (Empty {scene.gripper.id}),"
                        f"(skiros:contain {scene.gripper.id} {scene.products[0].id}),"
                        f"(skiros:contain {scene.box.id} {scene.products[0].id})")
    with pytest.raises(PlanningError, match="No plan reaches the goal") as info:
        PyperplanPlanner().plan(task)
    assert info.value.reason == "unsolvable"
    assert os.path.isfile(os.path.join(info.value.directory, "p01.pddl"))  # kept for debugging
    assert os.path.dirname(info.value.directory) == str(temp_root)
    assert info.value.directory in str(info.value)


def test_a_timeout_kills_the_planner(tmp_path):
    scene = Scene(n_products=40, n_locations=3)
    task = _task(scene, f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x))")
    planner = PyperplanPlanner(timeout=0.3, directory=str(tmp_path))
    with pytest.raises(PlanningError, match="timed out after 0.3 s") as info:
        planner.plan(task)
    assert info.value.reason == "timeout"
    assert planner.last_stats.process < 5


def test_cancel_kills_the_planner_and_a_later_call_plans_again(tmp_path):
    import threading

    scene = Scene(n_products=120, n_locations=3)
    task = _task(scene, f"(forall (?x - skiros:Product) (skiros:contain {scene.box.id} ?x))")
    planner = PyperplanPlanner(timeout=300, directory=str(tmp_path))
    started = threading.Event()
    run = planner._run

    def _run(*args):  # cancel once the planner child is running
        threading.Thread(target=lambda: (started.wait(), planner.cancel()), daemon=True).start()
        started.set()
        return run(*args)

    planner._run = _run
    with pytest.raises(PlanningError, match="cancelled") as info:
        planner.plan(task)
    assert info.value.reason == "cancelled"
    planner._run = run
    small = Scene(n_products=1)
    assert planner.plan(_task(small, f"(skiros:contain {small.box.id} {small.products[0].id})"))


def test_the_memory_cap_is_enforced(tmp_path):
    planner = PyperplanPlanner(memory_limit=300 * 1024 ** 2, timeout=120, directory=str(tmp_path))
    with pytest.raises(PlanningError, match="out of memory \\(cap 314572800 bytes\\)") as info:
        planner.plan(huge_grounding())
    assert info.value.reason == "memory"


def test_files_pyperplan_rejects_give_a_parse_error_with_the_path(scene, tmp_path):
    planner = PyperplanPlanner(directory=str(tmp_path))
    domain_file, problem_file, _ = planner.write(_task(scene, f"(Empty {scene.gripper.id})"), str(tmp_path))
    with open(problem_file) as f:
        text = f.read()
    with open(problem_file, "w") as f:
        f.write(text.replace("(:init", "(:init (skiros_contain nobody-1 nothing-2)"))
    with pytest.raises(PlanningError, match="pyperplan rejected the PDDL files.*nobody-1") as info:
        planner.plan_files(domain_file, problem_file)
    assert info.value.reason == "parse_error" and info.value.directory == str(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_plan_to_task_errors_and_the_choice_among_managers(scene, temp_root):
    task = _task(scene, f"(skiros:contain {scene.box.id} {scene.products[0].id})")
    plan = PyperplanPlanner().plan(task)
    with pytest.raises(TaskError, match="'pick', which no skill manager offers"):
        plan_to_task(plan, task, {"drive": scene.skills["drive"]})
    with pytest.raises(TaskError, match="'skiros:Product-99', which is not an element of the task"):
        plan_to_task([GroundAction("drive", (scene.table.id, "skiros:Product-99", scene.robot.id))], task,
                     scene.skills)
    with pytest.raises(TaskError, match="2 arguments, the skill takes 3"):
        plan_to_task([GroundAction("drive", (scene.table.id, scene.box.id))], task, scene.skills)
    other = SkillHolder("/other_robot", "skiros:Drive", "drive", scene.skills["drive"].ph)
    skills = dict(scene.skills, drive=[scene.skills["drive"], other])
    tree, _ = plan_to_task(plan, task, skills)
    assert tree.children[1].manager == "/test_robot"  # the manager of the step's robot (skiros:SkillMgr)


def test_plan_to_task_imports_no_message_package():
    """plan_to_task is core code: its SkillHolder comes from skiros2_skill.core (no skiros2_msgs, no rospy)."""
    import subprocess
    import sys

    code = ("import sys, skiros2_task.core.plan_to_task\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rospy', 'genpy', 'skiros2_msgs')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_the_peak_memory_of_a_planner_process_group_is_read_from_proc():
    # how a planner stuck at its memory cap is told from a slow one at the timeout
    import subprocess
    import sys

    from skiros2_task.core.planner import _group_peak_memory

    child = subprocess.Popen([sys.executable, "-c", "import sys, time; b = bytearray(200 * 1024 ** 2); "
                              "print('ready', flush=True); time.sleep(30)"], stdout=subprocess.PIPE, text=True,
                             start_new_session=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        assert _group_peak_memory(child.pid) >= 200 * 1024 ** 2
    finally:
        child.kill()
        child.wait()
    assert _group_peak_memory(child.pid) == 0  # nothing left in that group
