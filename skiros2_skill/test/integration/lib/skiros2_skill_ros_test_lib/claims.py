"""Skills of the claims tests (``test_claims_on_the_node.py``): hold conditions and ``ParamOptions.Lock`` checked by
a skill manager node while another world-model client changes the elements, and a skill whose ``onStart`` blocks
(as an action client's does while it waits for its server).

Each one runs until preempted (or for ``Ticks`` ticks) and says in every progress message what it saw of its
elements in that tick (the values the engine synced from the manager's world-model cache, the same copies its
conditions were checked on): a test can then tell the tick in which a change reached the manager.
"""

import itertools
import os
import time

from skiros2_common.core.abstract_skill import ParamOptions, SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.world_element import Element

STATE = "skiros:StateProperty"
MARK = "skiros:ClaimsMark"
"""A property the tests change to see a change reach the skill without touching its conditions."""


def _first(element, key):
    """The first value of ``element``'s property ``key`` as text ("-" when it has none)."""
    if element is None or not element.hasProperty(key, not_none=True):
        return "-"
    return str(element.getProperty(key).value)


class _Ticking(PrimitiveBase):
    """Counts its ticks; ``Ticks`` < 0 runs until preempted. ``seen()`` is what the progress message reports."""

    def seen(self):
        raise NotImplementedError

    def onStart(self):
        self.count = 0
        return True

    def execute(self):
        self.count += 1
        text = f"tick {self.count}: {self.seen()}"
        ticks = self.params["Ticks"].value
        if 0 <= ticks <= self.count:
            return self.success(text)
        return self.step(text)

    def onPreempt(self):
        return self.fail(f"Preempted at tick {self.count}", -1)


class HoldStateOk(SkillDescription):
    """Runs while ``Device``'s skiros:StateProperty is "Ok" (a hold condition on a property)."""

    def createDescription(self):
        self.addParam("Device", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Ticks", -1, ParamTypes.Optional)
        self.addHoldCondition(self.getPropCond("DeviceOk", STATE, "Device", "=", "Ok", True))


class hold_state_ok(_Ticking):
    """Reports ``state=<StateProperty> mark=<ClaimsMark>`` of its Device each tick."""

    def createDescription(self):
        self.setDescription(HoldStateOk(), self.__class__.__name__)

    def seen(self):
        device = self.params["Device"].value
        return f"state={_first(device, STATE)} mark={_first(device, MARK)}"


class HoldContained(SkillDescription):
    """Runs while ``Container skiros:contain Object`` holds (a hold condition on a relation)."""

    def createDescription(self):
        self.addParam("Container", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Object", Element("sumo:Object"), ParamTypes.Required)
        self.addParam("Ticks", -1, ParamTypes.Optional)
        self.addHoldCondition(self.getRelationCond("Contains", "skiros:contain", "Container", "Object", True))


class hold_contained(_Ticking):
    """Reports ``contain=<is the relation on the Container element> mark=<Object's ClaimsMark>`` each tick."""

    def createDescription(self):
        self.setDescription(HoldContained(), self.__class__.__name__)

    def seen(self):
        container = self.params["Container"].value
        obj = self.params["Object"].value
        contained = bool(container.getRelations(subj="-1", pred="skiros:contain", obj=obj.id))
        return f"contain={contained} mark={_first(obj, MARK)}"


class UseDevice(SkillDescription):
    """Locks ``Device`` (``ParamOptions.Lock``: Idle before, Busy while it runs, Idle after)."""

    def createDescription(self):
        self.addParam("Device", Element("sumo:Object"), ParamTypes.Required, [ParamOptions.Lock])
        self.addParam("Ticks", -1, ParamTypes.Optional)


class use_device(_Ticking):
    """Reports ``state=<StateProperty>`` of its Device each tick."""

    def createDescription(self):
        self.setDescription(UseDevice(), self.__class__.__name__)

    def seen(self):
        return f"state={_first(self.params['Device'].value, STATE)}"


class SlowStart(SkillDescription):
    """Its ``onStart`` waits until the file ``Release`` exists (at most 30 s; "" : no wait), as an action client's
    onStart waits for its server; then it runs, reporting which instance runs it."""

    def createDescription(self):
        self.addParam("Release", "", ParamTypes.Optional)
        self.addParam("Ticks", -1, ParamTypes.Optional)


class slow_start(_Ticking):
    """Reports ``instance <n>`` each tick: n numbers the instances of this class in the process."""

    _serials = itertools.count(1)

    def createDescription(self):
        self.setDescription(SlowStart(), self.__class__.__name__)

    def onInit(self):
        self.serial = next(slow_start._serials)
        return True

    def onStart(self):
        path = self.params["Release"].value
        deadline = time.monotonic() + 30.0
        while path and not os.path.exists(path) and time.monotonic() < deadline:
            time.sleep(0.01)
        return super().onStart()

    def seen(self):
        return f"instance {self.serial}"
