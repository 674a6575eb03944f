"""Compound skills of the benchmark: wide parallel trees of spinning primitives."""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_skill.core.skill import ParallelFf, SkillBase


class BenchTree(SkillDescription):
    """``Groups`` parallel groups of ``Width`` spinning primitives: 2 + Groups * (Width + 1) nodes with the root."""

    def createDescription(self):
        self.addParam("Groups", 4, ParamTypes.Optional)
        self.addParam("Width", 6, ParamTypes.Optional)
        self.addParam("Ticks", -1, ParamTypes.Optional)


class bench_tree(SkillBase):
    def createDescription(self):
        self.setDescription(BenchTree(), self.__class__.__name__)

    def expand(self, skill):
        groups = self.params["Groups"].value
        width = self.params["Width"].value
        ticks = self.params["Ticks"].value
        skill.setProcessor(ParallelFf())
        for g in range(groups):
            group = self.skill(ParallelFf())
            for w in range(width):
                group.addChild(self.skill("Spin", "spin", specify={"Ticks": ticks, "Name": f"s{g}_{w}"}))
            skill.addChild(group)
