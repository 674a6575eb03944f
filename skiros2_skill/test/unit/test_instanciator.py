"""Loading libraries and choosing implementations: leaf classes, onInit refusal, alternatives, busy instances."""

import pytest
from skiros2_skill_test_lib.devices import navigate_fly

from skiros2_common.core.abstract_skill import State
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_skill.core.instanciator import SkillInstanciator
from skiros2_skill.core.skill import ParallelFf, SkillBase, SkillWrapper
from skiros2_skill.core.skill_utils import SkillInstanciator as CompatInstanciator


@pytest.fixture(autouse=True)
def _clear():
    del navigate_fly.used[:]


def test_load_library_registers_every_implementation_and_description(wmi):
    inst = SkillInstanciator(wmi)
    classes = {c.__name__ for c in inst.load_library("skiros2_skill_test_lib")}
    assert {"Scripted", "scripted", "Navigate", "navigate_fly", "navigate_drive", "navigate_teleport", "Pick",
            "pick_fake", "TestSkill", "test_skill_sequence", "test_skill_parallel"} <= classes
    assert CompatInstanciator is SkillInstanciator


def test_add_instance_and_on_init_refusal(wmi, caplog):
    inst = SkillInstanciator(wmi)
    inst.load_library("skiros2_skill_test_lib")
    prim = inst.add_instance("scripted")
    assert isinstance(prim, PrimitiveBase) and prim.type == "skiros:Scripted" and prim.label == "scripted"
    assert prim.state is State.Idle
    assert isinstance(inst.add_instance("test_skill_sequence"), SkillBase)
    assert inst.add_instance("refusing") is None
    assert "onInit returned False" in caplog.text
    assert inst.get_instances("skiros:Refusing") == []
    with pytest.raises(KeyError):
        inst.add_instance("no_such_skill")
    with pytest.raises(KeyError):
        SkillWrapper("skiros:NoSuchSkill", "", inst)


def test_wrapper_gets_a_description_copy(instanciator):
    w1 = SkillWrapper("skiros:Scripted", "", instanciator)
    w2 = SkillWrapper("skiros:Scripted", "", instanciator)
    w1.specifyParamDefault("Name", "one")
    assert w2.params["Name"].value == "scripted"
    assert set(w1.params.keys()) == {"Name", "Ticks", "Outcome", "Robot"}
    assert w1.label == "" and w1.instance is None


def test_label_empty_uses_the_first_implementation(build):
    task = build.task(build.skill("Navigate", "", Target=build.wmi.add("skiros:Location", "t")))
    # navigate_fly needs a flying robot (its own pre condition): the next implementation is tried;
    # navigate_teleport needs a teleporter that grounding does not find; navigate_drive runs
    assert task.run() is State.Success, task.message
    assert navigate_fly.used == ["navigate_drive"]
    assert task.root.children[0].label == "navigate_drive"


def test_first_implementation_when_it_can_run(build, wmi):
    wmi.set_property(wmi.robot.id, "skiros:CanFly", True)
    task = build.task(build.skill("Navigate", "", Target=wmi.add("skiros:Location", "t")))
    assert task.run() is State.Success
    assert navigate_fly.used == ["navigate_fly"]


def test_alternatives_after_grounding_failure(build, wmi, instanciator):
    wmi.add("skiros:LargeBox", "teleporter")
    wrapper = build.skill("Navigate", "", Target=wmi.add("skiros:Location", "t"))
    task = build.task(wrapper)
    assert task.run() is State.Success
    assert navigate_fly.used == ["navigate_teleport"]
    assert "Teleporter" in wrapper.params  # added by that implementation's modifyDescription
    # a wrapper moved to another implementation loses what the previous one added
    drive = instanciator.get_instances("skiros:Navigate")[-1]
    wrapper.setInstance(drive)
    assert "Teleporter" not in wrapper.params


def test_all_implementations_failing_reports_each(build):
    task = build.task(build.skill("Navigate", "", Target=build.wmi.add("skiros:Location", "t")))
    build.instanciator._instances["skiros:Navigate"] = [
        i for i in build.instanciator._instances["skiros:Navigate"] if i.label != "navigate_drive"]
    assert task.run() is State.Failure
    node = task.root.children[0]
    assert "navigate_fly:" in node.progress_msg and "navigate_teleport:" in node.progress_msg
    assert "CanFly" in node.progress_msg and "Teleporter" in node.progress_msg


def test_requested_label_is_not_replaced(build):
    task = build.task(build.skill("Navigate", "navigate_fly", Target=build.wmi.add("skiros:Location", "t")))
    assert task.run() is State.Failure
    assert navigate_fly.used == []


def test_label_added_on_demand(wmi):
    inst = SkillInstanciator(wmi)
    inst.load_library("skiros2_skill_test_lib")
    wrapper = SkillWrapper("skiros:Scripted", "scripted", inst)
    assert inst.get_instances("skiros:Scripted") == []
    assert inst.assign_instance(wrapper)
    assert wrapper.instance.label == "scripted"
    assert not inst.assign_instance(SkillWrapper("skiros:Scripted", "", inst), ["scripted"])


def test_running_instances_are_not_shared(build, instanciator):
    before = len(instanciator.get_instances("skiros:Scripted"))
    task = build.task(build.node(ParallelFf(), *[build.scripted(f"p{i}", 3) for i in range(3)]))
    task.tick()
    nodes = task.root.children[0].children
    assert len({id(n.instance) for n in nodes}) == 3
    assert len(instanciator.get_instances("skiros:Scripted")) == before + 2
    assert task.run() is State.Success
    # finished instances are reused, not duplicated again
    again = build.task(build.node(ParallelFf(), *[build.scripted(f"q{i}", 2) for i in range(3)]))
    assert again.run() is State.Success
    assert len(instanciator.get_instances("skiros:Scripted")) == before + 2


def test_an_instance_held_for_a_start_phase_is_not_given_to_another_node(wmi):
    inst = SkillInstanciator(wmi)
    inst.load_library("skiros2_skill_test_lib")
    first, second = (SkillWrapper("skiros:Scripted", "scripted", inst) for _ in range(2))
    assert inst.assign_instance(first) and first.instance.state is State.Idle
    assert inst.assign_instance(second)
    assert second.instance is not first.instance  # Idle, but held: its onStart may still be running
    held = first.instance
    inst.release(first)
    third = SkillWrapper("skiros:Scripted", "scripted", inst)
    assert inst.assign_instance(third) and third.instance is held
    assert len(inst.get_instances("skiros:Scripted")) == 2


def test_skill_type_normalisation(instanciator):
    base = instanciator.get_instances("skiros:TestSkill")[0]
    for spelling in ("TestPrimitive", ":TestPrimitive", "skiros:TestPrimitive"):
        assert base.skill(spelling, "").type == "skiros:TestPrimitive"
    node = base.skill(ParallelFf())
    assert node.type == ":Skill" and node.label == "|ff|"
    assert base.getNode(ParallelFf()).label == "|ff|"
    assert base.getSkill("TestPrimitive").type == "skiros:TestPrimitive"
    child = base.skill("TestPrimitive", "test_primitive", remap={"Force": "F2"}, specify={"Count": 9})
    assert "F2" in child.params and child.params["Count"].value == 9 and child.params["Count"].default == 9
