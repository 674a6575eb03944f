"""Primitives whose effects a test can observe from outside the skill manager: progress messages and files."""

import time

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element


class Stamp(SkillDescription):
    """Writes the wall time of its first execute into ``File`` (the start latency benchmark)."""

    def createDescription(self):
        self.addParam("File", "", ParamTypes.Required)


class stamp(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Stamp(), self.__class__.__name__)

    def execute(self):
        now = time.time()
        with open(self.params["File"].value, "w") as f:
            f.write(repr(now))
        return self.success(f"stamped {now!r}")


class Spin(SkillDescription):
    """Runs ``Ticks`` ticks (-1: until preempted); its progress message is ``tick <n>``."""

    def createDescription(self):
        self.addParam("Ticks", -1, ParamTypes.Optional)
        self.addParam("Name", "spin", ParamTypes.Optional)


class spin(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Spin(), self.__class__.__name__)

    def onStart(self):
        self.count = 0
        return True

    def execute(self):
        self.count += 1
        ticks = self.params["Ticks"].value
        if 0 <= ticks <= self.count:
            return self.success(f"tick {self.count}")
        return self.step(f"tick {self.count}")

    def onPreempt(self):
        return self.fail(f"Preempted at tick {self.count}", -1)


class Boom(SkillDescription):
    """Raises in execute."""

    def createDescription(self):
        self.addParam("Text", "boom in execute", ParamTypes.Optional)


class boom(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Boom(), self.__class__.__name__)

    def execute(self):
        raise RuntimeError(self.params["Text"].value)


class WhoAmI(SkillDescription):
    """Says which robot it runs for (the implicit Robot parameter)."""

    def createDescription(self):
        pass


class who_am_i(PrimitiveBase):
    def createDescription(self):
        self.setDescription(WhoAmI(), self.__class__.__name__)

    def execute(self):
        robot = self.params["Robot"].value
        return self.success(f"robot={robot.id} label={robot.label}")


class UseArm(SkillDescription):
    """The arm is inferred through the robot: ``Robot skiros:hasA Arm``."""

    def createDescription(self):
        self.addParam("Arm", Element("rparts:ArmDevice"), ParamTypes.Inferred)
        self.addPreCondition(self.getRelationCond("RobotHasArm", "skiros:hasA", "Robot", "Arm", True))


class use_arm(PrimitiveBase):
    def createDescription(self):
        self.setDescription(UseArm(), self.__class__.__name__)

    def execute(self):
        p = self.params
        return self.success(f"robot={p['Robot'].value.id} arm={p['Arm'].value.id}")


class Put(SkillDescription):
    """Writes ``Value`` into ``Shared`` (a type-only parameter: it goes to the blackboard)."""

    def createDescription(self):
        self.addParam("Shared", int, ParamTypes.Optional)
        self.addParam("Value", 1, ParamTypes.Optional)


class put(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Put(), self.__class__.__name__)

    def execute(self):
        self.params["Shared"].value = self.params["Value"].value
        return self.success(f"Shared={self.params['Shared'].value}")


class Report(SkillDescription):
    """Reports the ``Shared`` it reads from the blackboard."""

    def createDescription(self):
        self.addParam("Shared", int, ParamTypes.Optional)


class report(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Report(), self.__class__.__name__)

    def execute(self):
        return self.success(f"Shared={self.params['Shared'].value}")


class Hold(SkillDescription):
    """Runs ``Ticks`` ticks, then succeeds."""

    def createDescription(self):
        self.addParam("Ticks", 3, ParamTypes.Optional)


class hold(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Hold(), self.__class__.__name__)

    def onStart(self):
        self.count = 0
        return True

    def execute(self):
        self.count += 1
        if self.count >= self.params["Ticks"].value:
            return self.success(f"held {self.count}")
        return self.step(f"holding {self.count}")


class Typed(SkillDescription):
    """One parameter of each kind the ``skill`` CLI parses."""

    def createDescription(self):
        self.addParam("Number", 1.5, ParamTypes.Required)
        self.addParam("Count", 2, ParamTypes.Optional)
        self.addParam("Flag", False, ParamTypes.Optional)
        self.addParam("Text", "", ParamTypes.Optional)
        self.addParam("Table", dict, ParamTypes.Optional)
        self.addParam("Object", Element("sumo:Object"), ParamTypes.Optional)


class typed(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Typed(), self.__class__.__name__)

    def execute(self):
        p = self.params
        obj = p["Object"].value
        return self.success(f"Number={p['Number'].value!r} Count={p['Count'].value!r} Flag={p['Flag'].value!r} "
                            f"Text={p['Text'].value!r} Table={p['Table'].value!r} "
                            f"Object={obj.id if obj is not None else None}")


class Fly(SkillDescription):
    """Needs a robot that can fly (a pre condition on the implicit Robot parameter only)."""

    def createDescription(self):
        self.addPreCondition(self.getPropCond("CanFly", "skiros:CanFly", "Robot", "=", True, True))


class fly(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Fly(), self.__class__.__name__)

    def execute(self):
        return self.success(f"flown by {self.params['Robot'].value.id}")
