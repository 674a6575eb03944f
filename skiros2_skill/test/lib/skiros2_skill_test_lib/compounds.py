"""Compound skills as in the original test library: sequences and parallels with remaps and specify."""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import ParallelFf, SerialStar, SkillBase


class TestSkill(SkillDescription):
    def createDescription(self):
        self.addParam("Force", 1.0, ParamTypes.Optional)


class test_skill_sequence(SkillBase):
    """SerialStar of two test primitives, one with its Force specified."""

    def createDescription(self):
        self.setDescription(TestSkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill("TestPrimitive", "test_primitive"),
            self.skill("TestPrimitive", "test_primitive", specify={"Force": 2.0}),
        )


class test_skill_parallel(SkillBase):
    """ParallelFf of three test primitives."""

    def createDescription(self):
        self.setDescription(TestSkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(ParallelFf())
        skill(
            self.skill("TestPrimitive", "test_primitive", specify={"Count": 2}),
            self.skill("TestPrimitive", "test_primitive", specify={"Count": 4}),
            self.skill("TestPrimitive", "test_primitive", specify={"Count": 3}),
        )


class test_skill_sequence_of_parallels(SkillBase):
    def createDescription(self):
        self.setDescription(TestSkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill(ParallelFf())(
                self.skill("TestPrimitive", "test_primitive"),
                self.skill("TestPrimitive", "test_primitive"),
            ),
            self.skill(ParallelFf())(
                self.skill("TestPrimitive", "test_primitive"),
            ),
        )


class ProduceConsume(SkillDescription):
    """A producer writes ``Result``; a consumer reads it (through remaps)."""

    def createDescription(self):
        self.addParam("Result", int, ParamTypes.Optional)


class produce_consume(SkillBase):
    def createDescription(self):
        self.setDescription(ProduceConsume(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill("Produce", "produce", remap={"Out": "Result"}, specify={"Value": 7}),
            self.skill("Consume", "consume", remap={"In": "Result"}, specify={"Label": "inner"}),
        )


class RemapChain(SkillDescription):
    def createDescription(self):
        self.addParam("Final", int, ParamTypes.Optional)


class remap_chain(SkillBase):
    """A remap on a node propagates to its subtree, and chains collapse: Out -> Mid -> Final."""

    def createDescription(self):
        self.setDescription(RemapChain(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        inner = self.skill(SerialStar())(
            self.skill("Produce", "produce", remap={"Out": "Mid"}, specify={"Value": 5}),
        )
        inner.remap("Mid", "Final")
        skill(inner, self.skill("Consume", "consume", remap={"In": "Final"}, specify={"Label": "chain"}))


class PickCompound(SkillDescription):
    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Required)
        self.addParam("Part", Element("skiros:Product"), ParamTypes.Required)


class pick_compound(SkillBase):
    """Runs the pick with Object remapped to Part."""

    def createDescription(self):
        self.setDescription(PickCompound(), self.__class__.__name__)

    def expand(self, skill):
        skill(self.skill("Pick", "pick_fake", remap={"Object": "Part"}))


class Planner(SkillDescription):
    def createDescription(self):
        self.addParam("Steps", 2, ParamTypes.Optional)


class planner(SkillBase):
    """Like the std task_plan: no children at first; execute adds them, then follows them."""

    def createDescription(self):
        self.setDescription(Planner(), self.__class__.__name__)
        self._expand_on_start = True

    def expand(self, skill):
        self._node = skill
        self._planned = 0

    def execute(self):
        if self._planned < 1:
            self._planned += 1
            return self.step("planning")
        if not self._node.hasChildren():
            self._node.setProcessor(SerialStar())
            for i in range(self.params["Steps"].value):
                self._node.addChild(self.skill("Scripted", "scripted", specify={"Name": f"step{i}", "Ticks": 1}))
            return self.step("planned")
        return None
