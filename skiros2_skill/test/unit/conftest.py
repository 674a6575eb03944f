"""Fixtures of the skill engine tests: the test skill library on sys.path, an in-process world model with a
small scene, an instanciator with the test library loaded, and a helper that builds and runs tasks."""

import os
import sys

import pytest

_LIB = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "lib")
if _LIB not in sys.path:
    sys.path.insert(0, _LIB)

from local_wmi import LocalWorldModelInterface  # noqa: E402
from skiros2_skill_test_lib import journal  # noqa: E402
from skiros2_skill_test_lib.primitives import gate  # noqa: E402

from skiros2_skill.core.instanciator import SkillInstanciator  # noqa: E402
from skiros2_skill.core.skill import Root, Skill, SkillWrapper  # noqa: E402
from skiros2_skill.core.task import Task  # noqa: E402

IMPLEMENTATIONS = [
    "scripted", "test_primitive", "produce", "consume", "unset", "pop_queue", "push_queue", "make_element",
    "pick_fake", "goto", "watch", "use_camera", "navigate_fly", "navigate_teleport", "navigate_drive",
    "test_skill_sequence", "test_skill_parallel", "test_skill_sequence_of_parallels", "produce_consume",
    "remap_chain", "pick_compound", "planner", "gate", "observe", "misbehave",
]


@pytest.fixture
def wmi():
    """A fresh scene with one robot (skiros:test_robot, cora:Robot) on the real world model core."""
    w = LocalWorldModelInterface()
    w.robot = w.add("cora:Robot", "test_robot", {"skiros:SkillMgr": "test_robot"})
    return w


@pytest.fixture
def instanciator(wmi):
    inst = SkillInstanciator(wmi)
    inst.load_library("skiros2_skill_test_lib")
    for name in IMPLEMENTATIONS:
        inst.add_instance(name)
    journal.clear()
    gate.SCRIPT.clear()
    gate.NOW.clear()
    return inst


class Builder:
    """Builds tree nodes and tasks for a test: ``b.skill("Scripted", "scripted", Name="a", Ticks=2)``."""

    def __init__(self, wmi, instanciator):
        self.wmi = wmi
        self.instanciator = instanciator

    def skill(self, stype, label="", remap=None, **specify):
        node = SkillWrapper(stype if ":" in stype else "skiros:" + stype, label, self.instanciator)
        for k, v in (remap or {}).items():
            node.remap(k, v)
        for k, v in specify.items():
            node.specifyParamDefault(k, v)
        return node

    def scripted(self, name, ticks=1, outcome="success"):
        return self.skill("Scripted", "scripted", Name=name, Ticks=ticks, Outcome=outcome)

    def gate(self, name, *outcomes):
        """A gate skill; ``outcomes`` are the results of its successive starts (the last one stays)."""
        if outcomes:
            gate.SCRIPT[name] = list(outcomes)
        return self.skill("Gate", "gate", Name=name)

    def node(self, processor, *children):
        return Skill(processor.printType(), processor, self.wmi)(*children)

    def task(self, *children, blackboard=None):
        root = Root("root", self.wmi)
        root(*children)
        return Task(root, self.wmi, self.instanciator, blackboard)


@pytest.fixture
def build(wmi, instanciator):
    return Builder(wmi, instanciator)
