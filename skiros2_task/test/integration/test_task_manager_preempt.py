"""Cancel and timeout of a long planning on the task manager node (a scene of many products, its own system:
world model, skill manager and a task manager with a short planner timeout)."""

import os

import pytest

N_PRODUCTS = 150
PLANNER_TIMEOUT = 4.0


@pytest.fixture(scope="module")
def system(ros_node, tm_helpers, tmp_path_factory):
    nodes = tm_helpers.start_system(ros_node, str(tmp_path_factory.mktemp("tm_preempt")),
                                    planner_timeout=PLANNER_TIMEOUT)
    yield nodes
    nodes.stop()


@pytest.fixture(scope="module")
def scene(system, tm_helpers):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return tm_helpers.build_scene(WorldModelInterface("test_task_manager_preempt"), n_products=N_PRODUCTS)


def _goal(scene):
    return f"(forall (?x - skiros:Starter) (skiros:contain {scene.target_box.id} ?x))"


def planner_children(tm_dir):
    """The pids of the planner processes working on files of ``tm_dir``."""
    pids = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().decode(errors="replace")
        except OSError:
            continue
        if "_pyperplan_worker" in cmd and tm_dir in cmd:
            pids.append(int(pid))
    return pids


def test_e_cancel_during_planning_preempts_and_kills_the_planner(system, scene):
    from actionlib_msgs.msg import GoalStatus

    import skiros2_msgs.msg as msgs
    from skiros2_common.ros.actions import send_goal
    from skiros2_common.testing import wait_for

    send_goal(system.client, msgs.AssignTaskGoal(author="test", goals=_goal(scene)))
    assert wait_for(lambda: planner_children(system.tm_dir), 30.0), system.output("tm")[-3000:]
    system.client.cancel_goal()
    assert system.client.wait_for_result(_seconds(30.0)), "no result after the cancel"
    assert system.client.get_state() == GoalStatus.PREEMPTED, system.output("tm")[-3000:]
    assert system.client.get_result().progress_code == 1
    assert wait_for(lambda: not planner_children(system.tm_dir), 10.0), "the planner child is still running"
    assert "preempted" in system.output("tm")


def test_a_planning_past_the_timeout_fails_with_the_reason(system, scene, tm_helpers):
    from actionlib_msgs.msg import GoalStatus

    state, result = tm_helpers.assign(system.client, _goal(scene))
    assert state == GoalStatus.ABORTED
    assert result.progress_code == 1
    assert "timed out" in result.progress_message, result.progress_message


def test_the_task_manager_still_plans_after_a_cancel(system, scene, tm_helpers):
    state, result = tm_helpers.assign(system.client, f"(skiros:contain {scene.start_box.id} {scene.products[0].id})")
    assert result.progress_code == 2, result.progress_message


def test_preempting_task_plan_while_planning_cancels_the_planning(system, scene, tm_helpers):
    from skiros2_common.testing import wait_for
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    smi = SkillManagerInterface(tm_helpers.MANAGER, "test_task_manager_preempt")
    seen = []
    smi.set_monitor_cb(seen.append)
    try:
        skill = smi.get_skill("task_plan")
        skill.ph.specify("Goal", _goal(scene))
        tid = smi.execute(skill_list=[skill])
        assert tid >= 0
        assert wait_for(lambda: planner_children(system.tm_dir), 30.0), system.output("tm")[-3000:]
        smi.preempt_one(tid)
        end = smi.wait_for_task(tid, 30.0)
        assert end is not None and end.state == end.FAILURE, end
    finally:
        smi.shutdown()
    nodes = [p for m in seen for p in m.progress if p.task_id == tid and p.label == "task_plan"]
    assert nodes and nodes[-1].progress_code == -100, nodes[-1:]
    assert wait_for(lambda: not planner_children(system.tm_dir), 10.0), "the planner child is still running"


def _seconds(s):
    import rospy

    return rospy.Duration(s)
