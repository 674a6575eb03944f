# The original skiros2_template_lib's skills, as a library author wrote them for SkiROS2 on ROS 1.
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import Serial, SkillBase


#################################################################################
# Descriptions
#################################################################################

class MyPrimitive(SkillDescription):
    def createDescription(self):
        #=======Params=========
        self.addParam("WorldModelObject", Element("skiros:TransformationPose"), ParamTypes.Required)
        self.addParam("WorldModelOptional", Element("skiros:TransformationPose"), ParamTypes.Optional)
        self.addParam("DictionaryOptional", dict, ParamTypes.Optional)
        self.addParam("Boolean", False, ParamTypes.Required)
        self.addParam("Number", 0.0, ParamTypes.Required)


class MySkill(SkillDescription):
    def createDescription(self):
        #=======Params=========
        self.addParam("WorldModelObject", Element("skiros:TransformationPose"), ParamTypes.Required)


#################################################################################
# Implementations
#################################################################################

class my_primitive(PrimitiveBase):
    def createDescription(self):
        self.setDescription(MyPrimitive(), self.__class__.__name__)

    def onPreempt(self):
        return self.success("Preempted")

    def onStart(self):
        return True

    def execute(self):
        if self._progress_code < 10:
            return self.step("Step {}".format(self._progress_code))
        return self.success("Done")


class my_skill(SkillBase):
    def createDescription(self):
        self.setDescription(MySkill(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(Serial())
        skill(
            self.skill("MyPrimitive", "", specify={"Number": 42.0}),
        )
