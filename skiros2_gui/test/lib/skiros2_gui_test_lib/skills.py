"""Skills the GUI tests drive: a primitive that runs a number of ticks (or until stopped), one with a parameter of
every type that reports the values it got, and compound skills whose trees have processors of every kind."""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill import ParallelFf, ParallelFs, SerialStar, SkillBase


class GuiStep(SkillDescription):
    """Runs ``Ticks`` ticks (-1: until stopped) saying ``<Name> <n>/<Ticks>``; fails at the end if ``Fail``."""

    def createDescription(self):
        self.addParam("Name", "step", ParamTypes.Optional)
        self.addParam("Ticks", -1, ParamTypes.Optional)
        self.addParam("Fail", False, ParamTypes.Optional)


class gui_step(PrimitiveBase):
    def createDescription(self):
        self.setDescription(GuiStep(), self.__class__.__name__)

    def onStart(self):
        self.count = 0
        return True

    def execute(self):
        self.count += 1
        p = self.params
        ticks, name = p["Ticks"].value, p["Name"].value
        robot = p["Robot"].value
        text = f"{name} {self.count}/{ticks if ticks >= 0 else 'inf'} on {robot.label}"
        if 0 <= ticks <= self.count:
            return self.fail(text, -1) if p["Fail"].value else self.success(text)
        return self.step(text)

    def onPreempt(self):
        return self.fail(f"stopped at tick {self.count}", -1)


class GuiTyped(SkillDescription):
    """A parameter of every type; the skill's message reports what it got (repr of each value)."""

    def createDescription(self):
        self.addParam("Flag", False, ParamTypes.Required)
        self.addParam("Count", 3, ParamTypes.Required)
        self.addParam("Ratio", 0.5, ParamTypes.Required)
        self.addParam("Text", "a, b", ParamTypes.Required)
        self.addParam("Items", list, ParamTypes.Optional)
        self.addParam("Options", dict, ParamTypes.Optional)
        self.addParam("Object", Element("skiros:Product"), ParamTypes.Required)
        self.addParam("Place", Element("skiros:Location"), ParamTypes.Optional)
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))


class gui_typed(PrimitiveBase):
    def createDescription(self):
        self.setDescription(GuiTyped(), self.__class__.__name__)

    def execute(self):
        p = self.params
        got = {k: (p[k].value.id if isinstance(p[k].value, Element) else p[k].value) for k in
               ("Flag", "Count", "Ratio", "Text", "Items", "Options", "Object", "Arm")}
        return self.success(repr(got))


class GuiMission(SkillDescription):
    """A compound skill with a parallel, a selector and a sequence (the screenshots' tree)."""

    def createDescription(self):
        self.addParam("Ticks", 40, ParamTypes.Optional)


class gui_mission(SkillBase):
    def createDescription(self):
        self.setDescription(GuiMission(), self.__class__.__name__)

    def expand(self, skill):
        ticks = self.params["Ticks"].value

        def step(name, n, fail=False):
            return self.skill("GuiStep", "gui_step", specify={"Name": name, "Ticks": n, "Fail": fail})

        skill.setProcessor(SerialStar())
        skill(
            step("locate", max(1, ticks // 8)),
            self.skill(ParallelFf())(
                step("approach", ticks),
                step("open_gripper", max(1, ticks // 2)),
            ),
            self.skill(ParallelFs())(
                step("grasp", ticks * 2),
                step("watch_force", ticks * 4),
            ),
            step("place", ticks),
        )


class GuiBenchTree(SkillDescription):
    """30 nodes that keep running: 4 parallel groups of 6 steps and the root (the benchmark's task)."""

    def createDescription(self):
        pass


class gui_bench_tree(SkillBase):
    def createDescription(self):
        self.setDescription(GuiBenchTree(), self.__class__.__name__)

    def expand(self, skill):
        skill.setProcessor(ParallelFf())
        for g in range(4):
            group = self.skill(ParallelFf())
            for i in range(6):
                group.addChild(self.skill("GuiStep", "gui_step", specify={"Name": f"g{g}s{i}", "Ticks": -1}))
            skill.addChild(group)
