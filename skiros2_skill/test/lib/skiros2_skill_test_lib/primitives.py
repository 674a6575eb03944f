"""Primitives scripted to succeed, fail, run, or raise; blackboard producers and consumers."""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element

from . import journal


class Scripted(SkillDescription):
    """Runs ``Ticks`` executes, then ends with ``Outcome``: success, failure, running (never ends), raise."""

    def createDescription(self):
        self.addParam("Name", "scripted", ParamTypes.Optional)
        self.addParam("Ticks", 1, ParamTypes.Optional)
        self.addParam("Outcome", "success", ParamTypes.Optional)


class scripted(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Scripted(), self.__class__.__name__)

    def onStart(self):
        self.count = 0
        journal.record("start", self.params["Name"].value)
        if self.params["Outcome"].value == "refuse":
            return self.startError("refused to start", -7)
        return True

    def execute(self):
        name = self.params["Name"].value
        journal.record("execute", name)
        self.count += 1
        if self.count < self.params["Ticks"].value:
            return self.step(f"{self.count}")
        outcome = self.params["Outcome"].value
        if outcome == "success":
            return self.success("done")
        if outcome == "failure":
            return self.fail("scripted failure", -3)
        if outcome == "raise":
            raise RuntimeError(f"{name} broke")
        return self.step(f"{self.count}")

    def onPreempt(self):
        journal.record("preempt", self.params["Name"].value)
        return self.fail("Preempted", -1)

    def onEnd(self):
        journal.record("end", self.params["Name"].value)
        return True


class TestPrimitive(SkillDescription):
    """As in the original test library: a force parameter; succeeds after a few ticks."""

    def createDescription(self):
        self.addParam("Force", 0.0, ParamTypes.Required)
        self.addParam("Count", 3, ParamTypes.Optional)


class test_primitive(PrimitiveBase):
    def createDescription(self):
        self.setDescription(TestPrimitive(), self.__class__.__name__)

    def onStart(self):
        self.ticks = 0
        return True

    def execute(self):
        self.ticks += 1
        journal.record("execute", f"test_primitive:{self.params['Force'].value}")
        if self.ticks < self.params["Count"].value:
            return self.step("ticking")
        return self.success(f"force {self.params['Force'].value}")


class Produce(SkillDescription):
    """Writes ``Value`` into ``Out`` (a type-only parameter, so the blackboard gets it)."""

    def createDescription(self):
        self.addParam("Out", int, ParamTypes.Optional)
        self.addParam("Value", 1, ParamTypes.Optional)


class produce(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Produce(), self.__class__.__name__)

    def execute(self):
        self.params["Out"].value = self.params["Value"].value
        return self.success("produced")


class Consume(SkillDescription):
    """Records the ``In`` it sees (type-only, Required) and the ``N`` it sees (with a default: keep_default)."""

    def createDescription(self):
        self.addParam("In", int, ParamTypes.Required)
        self.addParam("N", 2, ParamTypes.Optional)
        self.addParam("Label", "consume", ParamTypes.Optional)


class consume(PrimitiveBase):
    seen = []

    def createDescription(self):
        self.setDescription(Consume(), self.__class__.__name__)

    def execute(self):
        consume.seen.append((self.params["Label"].value, self.params["In"].value, self.params["N"].value))
        return self.success("consumed")


class Unset(SkillDescription):
    """Unsets ``Key`` (the blackboard loses it at the next merge)."""

    def createDescription(self):
        self.addParam("Out", int, ParamTypes.Optional)


class unset(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Unset(), self.__class__.__name__)

    def execute(self):
        self.params["Out"].unset()
        return self.success("unset")


class PopQueue(SkillDescription):
    """Consumes one value of ``Queue`` per tick (in place, as the original's trajectory consumer does)."""

    def createDescription(self):
        self.addParam("Queue", dict, ParamTypes.Optional)
        self.addParam("Expect", 2, ParamTypes.Optional)


class pop_queue(PrimitiveBase):
    popped = []

    def createDescription(self):
        self.setDescription(PopQueue(), self.__class__.__name__)

    def onStart(self):
        self.got = 0
        return True

    def execute(self):
        if self.params["Queue"].values:
            pop_queue.popped.append(self.params["Queue"].values.pop(0))
            self.got += 1
        if self.got >= self.params["Expect"].value:
            return self.success("all consumed")
        return self.step("waiting")


class PushQueue(SkillDescription):
    """Appends ``Count`` dicts to ``Queue``, one per tick, in place (``addValue``)."""

    def createDescription(self):
        self.addParam("Queue", dict, ParamTypes.Optional)
        self.addParam("Count", 2, ParamTypes.Optional)


class push_queue(PrimitiveBase):
    def createDescription(self):
        self.setDescription(PushQueue(), self.__class__.__name__)

    def onStart(self):
        self.sent = 0
        return True

    def execute(self):
        if self.sent < self.params["Count"].value:
            self.params["Queue"].addValue({"n": self.sent})
            self.sent += 1
            return self.step("pushed")
        return self.success("all pushed")


class MakeElement(SkillDescription):
    """Adds a new element to the world model and outputs it in ``Out`` (an Optional Element)."""

    def createDescription(self):
        self.addParam("Out", Element("skiros:Product"), ParamTypes.Optional)


class make_element(PrimitiveBase):
    def createDescription(self):
        self.setDescription(MakeElement(), self.__class__.__name__)

    def execute(self):
        e = Element("skiros:Product", "made")
        e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        self.params["Out"].value = self._wmi.add_element(e)
        return self.success("made")


class Refusing(SkillDescription):
    def createDescription(self):
        pass


class refusing(PrimitiveBase):
    """``onInit`` returns False: the instanciator does not load it."""

    def createDescription(self):
        self.setDescription(Refusing(), self.__class__.__name__)

    def onInit(self):
        return False


class Gate(SkillDescription):
    """Ends as the test script says: ``gate.SCRIPT[name]`` is a list of outcomes, one taken at each start (the
    last one stays); ``gate.NOW[name]``, when set, overrides it at every execute. Outcomes: success, failure,
    running."""

    def createDescription(self):
        self.addParam("Name", "gate", ParamTypes.Optional)


class gate(PrimitiveBase):
    SCRIPT = {}
    NOW = {}

    def createDescription(self):
        self.setDescription(Gate(), self.__class__.__name__)

    def onStart(self):
        name = self.params["Name"].value
        script = gate.SCRIPT.get(name, ["running"])
        self.outcome = script.pop(0) if len(script) > 1 else script[0]
        journal.record("start", name)
        return True

    def execute(self):
        name = self.params["Name"].value
        journal.record("execute", name)
        outcome = gate.NOW.get(name, self.outcome)
        if outcome == "success":
            return self.success("open")
        if outcome == "failure":
            return self.fail("closed", -3)
        return self.step("waiting")

    def onPreempt(self):
        journal.record("preempt", self.params["Name"].value)
        return self.fail("Preempted", -1)

    def onEnd(self):
        journal.record("end", self.params["Name"].value)
        return True


class Observe(SkillDescription):
    """Runs forever; records the ``Item`` it holds at each tick."""

    def createDescription(self):
        self.addParam("Item", Element("sumo:Object"), ParamTypes.Optional)


class observe(PrimitiveBase):
    seen = []

    def createDescription(self):
        self.setDescription(Observe(), self.__class__.__name__)

    def execute(self):
        observe.seen.append(self.params["Item"].value)
        return self.step("observing")
