"""Pre, hold and post conditions: checked at start, every tick (primitives included), and on success."""

from skiros2_skill_test_lib import journal

import skiros2_common.core.conditions as cond
from skiros2_common.core.abstract_skill import State
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import ParallelFf, SerialStar


def camera(wmi, state="Ok", label="cam"):
    return wmi.add("skiros:DepthCamera", label, {"skiros:StateProperty": state})


def test_precondition_failure_fails_at_start_with_code_minus_1(build):
    node = build.scripted("a")
    node.addPreCondition(cond.ConditionIsSpecified("NeverSpecified", "Missing", True))
    node.params.addParam("Missing", Element("skiros:Product"), 1)  # Optional: not grounded
    task = build.task(node)
    assert task.tick() is State.Failure
    assert node.progress_code == -1
    assert "NeverSpecified" in node.progress_msg
    assert journal.events("a", "start") == []  # onStart never ran
    assert "NeverSpecified" in task.message


def test_hold_condition_of_a_primitive_aborts_within_one_tick(build, wmi):
    cam = camera(wmi)
    task = build.task(build.node(ParallelFf(), build.skill("Watch", "watch", Name="w"),
                                 build.scripted("other", 100, "running")))
    assert task.tick() is State.Running
    assert task.tick() is State.Running
    wmi.set_property(cam.id, "skiros:StateProperty", "Broken")
    assert task.tick() is State.Failure  # the very next tick
    watch = task.root.children[0].children[0]
    assert watch.state is State.Failure
    assert watch.progress_code == -2
    assert "DeviceOk" in watch.progress_msg
    assert journal.events("w", "preempt") == [("preempt", "w")]
    assert journal.events("w", "end") == [("end", "w")]
    assert len(journal.events("w", "execute")) == 2  # no execute in the tick that found the condition false
    assert journal.events("other", "preempt") == [("preempt", "other")]


def test_hold_condition_of_a_compound_preempts_its_subtree(build, wmi):
    cam = camera(wmi)
    outer = build.node(SerialStar(), build.scripted("inner", 100, "running"))
    outer.params.addParam("Device", Element("skiros:DepthCamera"), 2)
    outer.specifyParamDefault("Device", wmi.get_element(cam.id))
    outer.addHoldCondition(cond.ConditionProperty("DeviceOk", "skiros:StateProperty", "Device", "=", "Ok", True))
    task = build.task(outer)
    assert task.tick() is State.Running
    wmi.set_property(cam.id, "skiros:StateProperty", "Broken")
    assert task.tick() is State.Failure
    assert outer.progress_code == -2 and "DeviceOk" in outer.progress_msg
    assert journal.events("inner", "preempt") == [("preempt", "inner")]
    assert journal.events("inner", "end") == [("end", "inner")]


def test_postcondition_failure(build, wmi):
    node = build.scripted("a")
    node.addPostCondition(cond.ConditionIsSpecified("OutputSet", "Out", True))
    node.params.addParam("Out", Element("skiros:Product"), 1)
    task = build.task(node)
    assert task.tick() is State.Failure
    assert node.progress_code == -3 and "OutputSet" in node.progress_msg


def test_postcondition_checked_only_on_success(build):
    node = build.scripted("a", 2)
    node.addPostCondition(cond.ConditionIsSpecified("OutputSet", "Out", True))
    node.params.addParam("Out", Element("skiros:Product"), 1)
    task = build.task(node)
    assert task.tick() is State.Running
    assert node.progress_code == 1


def test_hold_condition_true_keeps_running(build, wmi):
    camera(wmi)
    task = build.task(build.skill("Watch", "watch", Name="w"))
    assert [task.tick() for _ in range(5)] == [State.Running] * 5
    assert len(journal.events("w", "execute")) == 5
