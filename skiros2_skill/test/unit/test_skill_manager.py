"""The core SkillManager without ROS, on the in-process world model (LocalWorldModelInterface): its robot in the
world model, its skills and their class chain, tasks by id on its ticker, shutdown."""

import pytest
from skiros2_skill_test_lib import journal

from skiros2_common.core.abstract_skill import State
from skiros2_skill.core.skill_manager import CommandError, SkillLoadError, SkillManager
from skiros2_world_model.core.local_world_model_interface import LocalWorldModelInterface


@pytest.fixture
def local():
    return LocalWorldModelInterface("test_skill_manager")


@pytest.fixture
def manager(local):
    sm = SkillManager("", "skiros:test_robot", False, wmi=local)
    sm.load_skills("skiros2_skill_test_lib")
    sm.add_skill("scripted")
    journal.clear()
    yield sm
    sm.shutdown()


def scripted(sm, name, ticks=1, outcome="success"):
    holder = sm.skills["scripted"].copy()
    holder.ph["Name"].value, holder.ph["Ticks"].value, holder.ph["Outcome"].value = name, ticks, outcome
    return holder


def test_the_robot_is_instanciated_from_its_template_with_devices_and_start_location(manager, local):
    robot = local.get_element(manager.robot.id)
    assert manager.name == "/test_robot" and robot.label == "skiros:test_robot"
    assert robot.getProperty("skiros:SkillMgr").value == "/test_robot"
    assert local.get_relations("skiros:Scene-0", "skiros:contain", robot.id)
    assert robot.getRelations(pred="skiros:hasA") and robot.getRelations(pred="skiros:at")


def test_skills_are_registered_with_their_class_chain_and_removed_at_shutdown(local):
    sm = SkillManager("", "skiros:test_robot", False, wmi=local, node_name="/elsewhere/test_robot")
    assert sm.load_skills("skiros2_skill_test_lib")
    holder = sm.add_skill("scripted")
    assert sm.add_skill("scripted") is holder and holder.manager == "/elsewhere/test_robot"
    eid = sm.skill_elements["scripted"]
    assert local.get_relations(sm.robot.id, "skiros:hasSkill", eid)
    assert local.get_super_class("skiros:Scripted") == "skiros:Primitives"
    assert local.get_super_class("skiros:Primitives") == "skiros:Skiros2SkillTestLib"
    assert local.get_super_class("skiros:Skiros2SkillTestLib") == "skiros:Skill"
    with pytest.raises(SkillLoadError, match="Check skill_list"):
        sm.add_skill("no_such_skill")
    with pytest.raises(SkillLoadError, match="Cannot load the skill library 'no_such_library'"):
        sm.load_skills("no_such_library")
    sm.shutdown()
    assert not local.get_relations(sm.robot.id, "skiros:hasSkill", "")
    # started again: the robot is found by label and reused
    again = SkillManager("", "skiros:test_robot", False, wmi=local)
    assert again.robot.id == sm.robot.id
    again.shutdown()


def test_a_robot_without_template_is_a_bare_robot_in_the_scene(local):
    sm = SkillManager("", "skiros:nobody", False, wmi=local)
    assert sm.robot.type == "cora:Robot" and sm.robot.getProperty("skiros:SkillMgr").value == "/nobody"
    assert local.get_relations("skiros:Scene-0", "skiros:contain", sm.robot.id)
    sm.shutdown()


def test_tasks_by_id_run_on_the_ticker_and_end(manager):
    ended = []
    manager.observe_task_progress(lambda task: task.finished and ended.append(task.id))
    first = manager.add_task([scripted(manager, "a", 3)], start=True)
    second = manager.add_task([scripted(manager, "b", 2, "failure")])
    assert manager.wait_task(first, timeout=5) is State.Success
    assert second in manager.tasks and manager.tasks[second].paused
    assert manager.tick_once(second) == [second]
    assert manager.execute_task(second) == second
    assert manager.wait_task(second, timeout=5) is State.Failure
    assert sorted(ended) == sorted([first, second]) and not manager.tasks
    assert manager.wait_task(first, timeout=0) is State.Success  # ended tasks are remembered
    running = manager.add_task([scripted(manager, "c", 10**6, "running")], start=True)
    assert manager.preempt_task(-1) == [running]
    assert manager.wait_task(running, timeout=0) is State.Failure
    with pytest.raises(CommandError, match="no task 12345"):
        manager.pause(12345)
    with pytest.raises(CommandError, match="no skills to start"):
        manager.add_task([])


def test_a_task_blackboard_holds_this_managers_robot(manager):
    tid = manager.add_task([scripted(manager, "a")])
    assert manager.tasks[tid].blackboard["Robot"].value.id == manager.robot.id
    manager.preempt_task(tid)


def test_a_manager_needs_a_world_model_and_refuses_tasks_after_shutdown(manager):
    with pytest.raises(TypeError, match="needs a world model interface"):
        SkillManager("", "skiros:test_robot", False)
    manager.shutdown()
    with pytest.raises(CommandError, match="shutting down"):
        manager.add_task([scripted(manager, "a")])


def test_a_holder_with_children_becomes_a_compound_node_with_those_children(manager):
    manager.add_skill("test_skill_sequence")
    compound = manager.skills["test_skill_sequence"].copy()
    compound(scripted(manager, "first"), scripted(manager, "second"))
    tid = manager.add_task([compound], start=True)
    assert manager.wait_task(tid, timeout=5) is State.Success
    assert journal.events(event="execute") == [("execute", "first"), ("execute", "second")]
