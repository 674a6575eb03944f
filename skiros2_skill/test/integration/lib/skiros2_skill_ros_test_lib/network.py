"""A primitive for the tests across machines: a world-model write at a chosen moment of a task."""

import time

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element

MARK = "skiros:NetMark"


class Mark(SkillDescription):
    """Waits ``Duration`` seconds (ticking), then adds ``Mark`` to the values of ``Target``'s ``skiros:NetMark``."""

    def createDescription(self):
        self.addParam("Target", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Mark", "", ParamTypes.Required, description="the value added")
        self.addParam("Duration", 0.0, ParamTypes.Optional, description="seconds before the write")


class mark(PrimitiveBase):
    def createDescription(self):
        self.setDescription(Mark(), self.__class__.__name__)

    def onStart(self):
        self.started = time.monotonic()
        return True

    def execute(self):
        if time.monotonic() - self.started < self.params["Duration"].value:
            return self.step("waiting")
        target = self.params["Target"].value
        target.appendProperty(MARK, self.params["Mark"].value)
        self.wmi.update_element_properties(target)
        return self.success(f"{target.id} {MARK}: {', '.join(map(str, target.getProperty(MARK).values))}")
