"""task_plan with two robots and with failing steps, on a real system: world model, the skill managers /robot_a
and /robot_b (skill library skiros2_task_test_lib: pick_part, place_part, a grip check that fails once for
"slippery" parts), the task manager. Each robot stands at the containers of its own cell, so the plan gives each
part to the robot of its cell. task_plan runs on /robot_a: its steps run as its children, /robot_b's steps on
/robot_b through its ROS interface, independent steps at the same time; a failed step is re-planned."""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "lib"))
import robot_cells  # noqa: E402


@pytest.fixture(scope="module")
def system(ros_node, tm_helpers, tmp_path_factory):
    from skiros2_common.testing import clear_private_params
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    folder = str(tmp_path_factory.mktemp("tm_robots"))
    for name in ("/wm", "/robot_a", "/robot_b"):
        clear_private_params(name)
    nodes = tm_helpers.Nodes(ros_node, folder)
    try:
        os.makedirs(os.path.join(folder, "wm"), exist_ok=True)
        nodes.start("wm", ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                           f"_workspace_dir:={os.path.join(folder, 'wm')}", "_verbose:=false"],
                    ["/wm/get", "/wm/modify"])
        wmi = WorldModelInterface("test_task_plan_robots")
        a, b = robot_cells.add_robot(wmi, "robot_a"), robot_cells.add_robot(wmi, "robot_b")
        for name in ("robot_a", "robot_b"):
            nodes.start(name, robot_cells.manager_command(name), [f"/{name}/command"])
        nodes.client, nodes.tm_dir = tm_helpers.start_task_manager(nodes, "tm")
    except BaseException:
        nodes.stop()
        raise
    nodes.wmi, nodes.a, nodes.b = wmi, a, b
    yield nodes
    nodes.stop()


@pytest.fixture(scope="module")
def managers(system):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    smis = {name: SkillManagerInterface(f"/{name}", "test_task_plan_robots") for name in ("robot_a", "robot_b")}
    yield smis
    for smi in smis.values():
        smi.shutdown()


class Run:
    """A task_plan run on /robot_a, with every progress message of both managers recorded."""

    def __init__(self, managers, goal, replans=None):
        self.managers = managers
        self.messages = {name: [] for name in managers}
        for name, smi in managers.items():
            smi.set_monitor_cb(self.messages[name].append)
        skill = managers["robot_a"].get_skill("task_plan")
        skill.ph.specify("Goal", goal)
        if replans is not None:
            skill.ph.specify("Replans", replans)
        self.tid = managers["robot_a"].execute(skill_list=[skill])
        assert self.tid >= 0

    def wait(self, timeout=90.0):
        end = self.managers["robot_a"].wait_for_task(self.tid, timeout)
        for smi in self.managers.values():
            smi.set_monitor_cb(None)
        assert end is not None, f"task_plan did not end within {timeout} s"
        return end

    def nodes(self, manager="robot_a", label=None):
        """The SkillProgress of this run's nodes on ``manager`` (all tasks there for robot_b), in order."""
        out = []
        for msg in list(self.messages[manager]):
            for p in msg.progress:
                if (manager != "robot_a" or p.task_id == self.tid) and (label is None or p.label == label):
                    out.append(p)
        return out

    def plan_messages(self):
        return [p.progress_message for p in self.nodes(label="task_plan")]


def test_a_two_robot_goal_runs_each_step_on_its_robot_and_independent_steps_together(system, managers):
    wmi, a, b = system.wmi, system.a, system.b
    box_a, target_a = (robot_cells.add_location(wmi, f"two_{n}", a) for n in ("box_a", "target_a"))
    box_b, target_b = (robot_cells.add_location(wmi, f"two_{n}", b) for n in ("box_b", "target_b"))
    part_a, part_b = robot_cells.add_part(wmi, "two_part_a", box_a), robot_cells.add_part(wmi, "two_part_b", box_b)
    run = Run(managers, robot_cells.pick_and_place_goal([(part_a, target_a), (part_b, target_b)]))
    end = run.wait()
    assert end.state == end.SUCCESS, (end.progress_message, run.plan_messages()[-3:],
                                      system.output("robot_a")[-3000:])
    assert wmi.get_relations(target_a.id, "skiros:contain", part_a.id)
    assert wmi.get_relations(target_b.id, "skiros:contain", part_b.id)
    # robot_b's steps ran on robot_b (as tasks of its own), robot_a's as children of task_plan on robot_a
    labels_b = {p.label for p in run.nodes("robot_b")}
    assert {"pick_part", "place_part"} <= labels_b, labels_b
    local = {p.label for p in run.nodes() if p.parent_label == "task_plan"}
    assert {"pick_part", "place_part", "task_plan_step"} <= local, local
    # the remote steps' progress shows under task_plan
    remote = [p.progress_message for p in run.nodes(label="task_plan_step")]
    assert any("/robot_b task" in m and "wait" in m for m in remote), remote[-5:]
    # independent steps overlapped: one tree of task_plan shows a local and a remote step running at once
    overlap = False
    for msg in run.messages["robot_a"]:
        running = {p.label for p in msg.progress if p.task_id == run.tid and p.state == 3
                   and p.parent_label == "task_plan"}
        overlap |= {"task_plan_step"} < running
    assert overlap, "no moment with a step of each robot running"
    assert any("|plan|" in p.processor for p in run.nodes(label="task_plan"))


def test_stopping_task_plan_stops_its_steps_on_the_other_robot(system, managers):
    from skiros2_common.testing import wait_for

    wmi, b = system.wmi, system.b
    box_b, target_b = (robot_cells.add_location(wmi, f"stop_{n}", b) for n in ("box_b", "target_b"))
    part = robot_cells.add_part(wmi, "stop_part", box_b)
    run = Run(managers, robot_cells.pick_and_place_goal([(part, target_b)]))
    smi_b = managers["robot_b"]
    remote = wait_for(lambda: [t for t in smi_b.tasks], 30.0)
    assert remote, "no task started on robot_b"
    managers["robot_a"].preempt_one(run.tid)
    end = run.wait(30.0)
    assert end.state == end.FAILURE
    assert smi_b.wait_for_task(remote[0], 15.0) is not None, "the step on robot_b still runs"
    assert not any("planning again" in m for m in run.plan_messages())  # a stop does not re-plan
    assert not wmi.get_relations(target_b.id, "skiros:contain", part.id)


def test_a_step_that_fails_is_planned_again_from_the_world_model(system, managers):
    wmi, a = system.wmi, system.a
    box, target = (robot_cells.add_location(wmi, f"slip_{n}", a) for n in ("box", "target"))
    part = robot_cells.add_part(wmi, "slippery_part", box)
    run = Run(managers, robot_cells.pick_and_place_goal([(part, target)]))
    end = run.wait()
    assert end.state == end.SUCCESS, (end.progress_message, run.plan_messages()[-3:])
    messages = run.plan_messages()
    assert any("slipped out of the gripper; planning again" in m for m in messages), sorted(set(messages))
    assert any(m.startswith("Executing plan 2 (re-planned)") for m in messages), messages
    assert messages[-1] == "Goal reached after 2 plans"
    assert wmi.get_relations(target.id, "skiros:contain", part.id)


def test_a_precondition_failing_at_a_steps_start_is_planned_around(system, managers):
    import re

    from skiros2_common.testing import wait_for

    wmi, a = system.wmi, system.a
    box, shelf, target = (robot_cells.add_location(wmi, f"pre_{n}", a) for n in ("box", "shelf", "target"))
    parts = [robot_cells.add_part(wmi, f"pre_part{i}", box) for i in range(2)]
    run = Run(managers, robot_cells.pick_and_place_goal([(p, target) for p in parts]))
    first = wait_for(lambda: next((m for m in run.plan_messages() if m.startswith("Executing the plan")), None), 60.0)
    assert first, run.plan_messages()
    picked_first = re.search(r"1\. pick_part\([^)]*Part=([^,)]+)", first).group(1)
    later = next(p for p in parts if p.id != picked_first)
    # while the first pick runs (its motion takes a second), the other part is moved away from the box
    wmi.set_relation(box.id, "skiros:contain", later.id, False)
    wmi.set_relation(shelf.id, "skiros:contain", later.id, True)
    end = run.wait()
    assert end.state == end.SUCCESS, (end.progress_message, run.plan_messages()[-3:])
    messages = run.plan_messages()
    assert any("PartInContainer" in m and "planning again" in m for m in messages), messages
    assert any(m.startswith("Executing plan 2") and f"Container={shelf.id}" in m for m in messages), messages
    for p in parts:
        assert wmi.get_relations(target.id, "skiros:contain", p.id)


def test_re_planning_is_bounded_and_the_failure_says_how_many_plans_were_tried(system, managers):
    wmi, a = system.wmi, system.a
    box, target = (robot_cells.add_location(wmi, f"bound_{n}", a) for n in ("box", "target"))
    part = robot_cells.add_part(wmi, "slippery_bound", box)
    run = Run(managers, robot_cells.pick_and_place_goal([(part, target)]), replans=0)
    end = run.wait()
    assert end.state == end.FAILURE
    last = run.plan_messages()[-1]
    assert "slipped out of the gripper" in last and "1 plans tried, Replans=0" in last, last


def test_an_abstract_goal_is_planned_with_the_template_and_grounded_when_the_step_runs(system, managers):
    wmi, a = system.wmi, system.a
    box, target = (robot_cells.add_location(wmi, f"abs_{n}", a) for n in ("box", "target"))
    parts = [robot_cells.add_part(wmi, f"abs_part{i}", box, template="skiros:starter") for i in range(2)]
    run = Run(managers, f"(skiros:contain {target.id} skiros:starter)")
    end = run.wait()
    assert end.state == end.SUCCESS, (end.progress_message, run.plan_messages()[-3:])
    plan = next(m for m in run.plan_messages() if m.startswith("Executing the plan"))
    assert "Part=skiros:Starter" in plan, plan  # the planned step names the kind, not an element
    placed = [p for p in parts if wmi.get_relations(target.id, "skiros:contain", p.id)]
    assert len(placed) == 1, "one starter of the template's kind is in the target"
