"""A primitive that misbehaves in any phase, a condition and a processor that raise: the engine's isolation tests."""

import threading
import time

from py_trees import behaviour as _behaviour

import skiros2_common.core.conditions as cond
from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_skill.core.processors import Processor

from . import journal


class CustomStop(BaseException):  # noqa: N818 - named like what a library might raise to stop everything
    """A BaseException of a library's own."""


EXCEPTIONS = {"SystemExit": SystemExit, "KeyboardInterrupt": KeyboardInterrupt, "GeneratorExit": GeneratorExit,
              "CustomStop": CustomStop, "RuntimeError": RuntimeError}

#: set when a ``block`` phase is entered; the blocking ends when RELEASE is set
ENTERED = threading.Event()
RELEASE = threading.Event()


def reset_events():
    ENTERED.clear()
    RELEASE.clear()


class Misbehave(SkillDescription):
    """Raises ``Exception`` in ``Phase`` (onReset, onStart, execute, onPreempt, onEnd), or blocks in execute until
    RELEASE: ``Phase`` ``block`` (Python code, interruptible) or ``block_in_c`` (one Event.wait: only when it
    returns). Runs until preempted unless ``Phase`` is onEnd (then it succeeds at once)."""

    def createDescription(self):
        self.addParam("Name", "misbehave", ParamTypes.Optional)
        self.addParam("Exception", "SystemExit", ParamTypes.Optional)
        self.addParam("Phase", "execute", ParamTypes.Optional)


class misbehave(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Misbehave(), self.__class__.__name__)

    def _maybe_raise(self, phase):
        if self.params["Phase"].value == phase:
            name = self.params["Exception"].value
            raise EXCEPTIONS[name](f"{name} in {phase}")

    def onReset(self):
        # reset runs before the node's values reach the instance: read the phase from the last run's values
        if getattr(self, "raise_on_reset", None):
            raise EXCEPTIONS[self.raise_on_reset](f"{self.raise_on_reset} in onReset")

    def onStart(self):
        journal.record("start", self.params["Name"].value)
        self._maybe_raise("onStart")
        return True

    def execute(self):
        name = self.params["Name"].value
        journal.record("execute", name)
        phase = self.params["Phase"].value
        self._maybe_raise("execute")
        if phase == "block":
            ENTERED.set()
            end = time.monotonic() + 30.0  # a test that forgot RELEASE does not hang forever
            while not RELEASE.is_set() and time.monotonic() < end:
                time.sleep(0.001)
            journal.record("returned", name)
        elif phase == "block_in_c":
            ENTERED.set()
            RELEASE.wait(30.0)
            journal.record("returned", name)
        if phase == "onEnd":
            return self.success("done")
        return self.step("running")

    def onPreempt(self):
        journal.record("preempt", self.params["Name"].value)
        self._maybe_raise("onPreempt")
        return self.fail("Preempted", -1)

    def onEnd(self):
        journal.record("end", self.params["Name"].value)
        self._maybe_raise("onEnd")
        return True


class RaisingCondition(cond.ConditionBase):
    """A condition whose evaluation raises ``exc_type`` (it mentions no parameter)."""

    def __init__(self, exc_type):
        super().__init__("Raising", "", True)
        self.exc_type = exc_type

    def getKeys(self):
        return []

    def evaluate(self, ph, wmi):
        raise self.exc_type(f"{self.exc_type.__name__} in a condition")

    def setDesiredState(self, ph):
        pass


class _RaisingBehaviour(_behaviour.Behaviour):
    def __init__(self, exc_type):
        super().__init__("raising")
        self.exc_type = exc_type

    def update(self):
        raise self.exc_type(f"{self.exc_type.__name__} in a processor")


class RaisingProcessor(Processor):
    """A processor whose py_trees realisation raises ``exc_type`` when ticked (its children never run)."""

    symbol = "raising"

    def __init__(self, exc_type):
        self.exc_type = exc_type

    def build(self, name, children):
        top = _RaisingBehaviour(self.exc_type)
        return top, top
