"""Skills that misbehave: they raise any kind of exception in any phase, or block in execute. The isolation tests
run them next to well-behaved tasks on one skill manager."""

import os
import time

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase


class CustomStop(BaseException):  # noqa: N818 - named like what a library might raise to stop everything
    """A BaseException of a library's own, not an Exception."""


EXCEPTIONS = {
    "SystemExit": SystemExit,
    "KeyboardInterrupt": KeyboardInterrupt,
    "GeneratorExit": GeneratorExit,
    "CustomStop": CustomStop,
    "RuntimeError": RuntimeError,
}


class Raise(SkillDescription):
    """Raises ``Exception`` (SystemExit, KeyboardInterrupt, GeneratorExit, CustomStop, RuntimeError) in ``Phase``:
    execute, onStart, onPreempt (it runs until preempted) or onEnd (after a successful execute)."""

    def createDescription(self):
        self.addParam("Exception", "SystemExit", ParamTypes.Optional)
        self.addParam("Phase", "execute", ParamTypes.Optional)


class raiser(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Raise(), self.__class__.__name__)

    def _raise_in(self, phase):
        if self.params["Phase"].value == phase:
            name = self.params["Exception"].value
            raise EXCEPTIONS[name](f"{name} raised in {phase}")

    def onStart(self):
        self._raise_in("onStart")
        return True

    def execute(self):
        self._raise_in("execute")
        if self.params["Phase"].value == "onEnd":
            return self.success("done, now onEnd")
        return self.step("running until preempted")

    def onPreempt(self):
        self._raise_in("onPreempt")
        return self.fail("Preempted", -1)

    def onEnd(self):
        self._raise_in("onEnd")
        return True


class ResetBoom(SkillDescription):
    """Its onReset (at every start) raises SystemExit."""

    def createDescription(self):
        pass


class reset_boom(PrimitiveBase):
    def createDescription(self):
        self.setDescription(ResetBoom(), self.__class__.__name__)

    def onReset(self):
        raise SystemExit("SystemExit raised in onReset")


class Block(SkillDescription):
    """Blocks in its first execute for ``Seconds``: in one ``time.sleep`` (Mode ``sleep``, C code: Python cannot
    interrupt it) or in short sleeps (``slices``, Python code between them); then succeeds. Writes ``returned`` to
    ``File`` when execute returns, ``preempted`` when onPreempt runs."""

    def createDescription(self):
        self.addParam("Seconds", 5.0, ParamTypes.Optional)
        self.addParam("Mode", "sleep", ParamTypes.Optional)
        self.addParam("File", "", ParamTypes.Optional)


class block(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Block(), self.__class__.__name__)

    def _note(self, text):
        path = self.params["File"].value
        if path:
            with open(path + ".tmp", "w") as f:
                f.write(text)
            os.replace(path + ".tmp", path)

    def execute(self):
        seconds = self.params["Seconds"].value
        if self.params["Mode"].value == "slices":
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                time.sleep(0.01)
        else:
            time.sleep(seconds)
        self._note("returned")
        return self.success(f"blocked {seconds:g} s")

    def onPreempt(self):
        self._note("preempted")
        return self.fail("Preempted while blocking", -1)
