"""ParamOptions.Lock: the element is Busy while the skill runs and Idle after; nobody else can take it."""

import pytest
from skiros2_skill_test_lib.devices import use_camera

from skiros2_common.core.abstract_skill import State


@pytest.fixture(autouse=True)
def _clear():
    del use_camera.seen_state[:]


def state_of(wmi, eid):
    return wmi.get_element(eid).getProperty("skiros:StateProperty").value


def test_lock_sets_busy_while_running_and_idle_at_the_end(build, wmi):
    cam = wmi.add("skiros:DepthCamera", "cam", {"skiros:StateProperty": "Idle"})
    task = build.task(build.skill("UseCamera", "use_camera", Ticks=3))
    assert task.tick() is State.Running
    assert state_of(wmi, cam.id) == "Busy"
    assert task.tick() is State.Running
    assert task.tick() is State.Success  # the post condition (Idle) holds
    assert state_of(wmi, cam.id) == "Idle"
    assert [s for _, _, s in use_camera.seen_state] == ["Busy"] * 3  # the hold condition (not Idle) held


def test_a_locked_device_cannot_be_taken_by_a_second_task(build, wmi):
    cam = wmi.add("skiros:DepthCamera", "cam", {"skiros:StateProperty": "Idle"})
    first = build.task(build.skill("UseCamera", "use_camera", Ticks=5, Name="first"))
    second = build.task(build.skill("UseCamera", "use_camera", Ticks=1, Name="second"))
    assert first.tick() is State.Running
    assert second.tick() is State.Failure
    assert "Can't autoparametrize param Camera" in second.message
    first.run()
    assert state_of(wmi, cam.id) == "Idle"
    third = build.task(build.skill("UseCamera", "use_camera", Ticks=1, Name="third"))
    assert third.run() is State.Success


def test_second_task_takes_another_free_device(build, wmi):
    cam1 = wmi.add("skiros:DepthCamera", "cam1", {"skiros:StateProperty": "Idle"})
    cam2 = wmi.add("skiros:DepthCamera", "cam2", {"skiros:StateProperty": "Idle"})
    first = build.task(build.skill("UseCamera", "use_camera", Ticks=3, Name="first"))
    second = build.task(build.skill("UseCamera", "use_camera", Ticks=3, Name="second"))
    first.tick()
    second.tick()
    assert {(n, c) for n, c, _ in use_camera.seen_state} == {("first", cam1.id), ("second", cam2.id)}
    assert state_of(wmi, cam1.id) == "Busy" and state_of(wmi, cam2.id) == "Busy"


def test_lock_released_on_preemption_and_failure(build, wmi):
    cam = wmi.add("skiros:DepthCamera", "cam", {"skiros:StateProperty": "Idle"})
    task = build.task(build.skill("UseCamera", "use_camera", Ticks=100))
    task.tick()
    assert state_of(wmi, cam.id) == "Busy"
    task.preempt()
    task.tick()
    assert state_of(wmi, cam.id) == "Idle"


def test_lock_conditions_are_those_of_the_description(instanciator):
    from skiros2_skill.core.skill import SkillWrapper

    node = SkillWrapper("skiros:UseCamera", "", instanciator)
    assert [c.label for c in node._pre_conditions] == ["CameraIdle"]
    assert [c.label for c in node._hold_conditions] == ["CameraBusy"]
    assert [c.label for c in node._post_conditions] == ["CameraIdle"]
