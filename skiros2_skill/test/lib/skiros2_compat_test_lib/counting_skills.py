# The original skiros2_test_lib's skills: a counting primitive and compound skills over it.
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_skill.core.skill import ParallelFf, SerialStar, SkillBase


class TestPrimitive(SkillDescription):
    def createDescription(self):
        self.addParam("Force", 0.0, ParamTypes.Required)


class TestSkill(SkillDescription):
    def createDescription(self):
        self.addParam("Force", 0.0, ParamTypes.Required)


class test_primitive(PrimitiveBase):
    def createDescription(self):
        self.setDescription(TestPrimitive(), self.__class__.__name__)

    def onInit(self):
        self._ticks = 10
        return True

    def onStart(self):
        self._counter = 0
        return True

    def execute(self):
        if self._counter >= self._ticks:
            return self.success("Done after {} ticks".format(self._counter))
        self._counter += 1
        return self.step("Counting {}/{}".format(self._counter, self._ticks))


class test_skill_sequence(SkillBase):
    def createDescription(self):
        self.setDescription(TestSkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(SerialStar())
        skill(
            self.skill("TestPrimitive", "test_primitive"),
            self.skill("TestPrimitive", "test_primitive"),
        )


class test_skill_parallel(SkillBase):
    def createDescription(self):
        self.setDescription(TestSkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(ParallelFf())
        skill(
            self.skill("TestPrimitive", "test_primitive"),
            self.skill("TestPrimitive", "test_primitive"),
            self.skill("TestPrimitive", "test_primitive"),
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
                self.skill("TestPrimitive", "test_primitive"),
            ),
        )
