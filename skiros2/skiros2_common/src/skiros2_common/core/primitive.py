"""PrimitiveBase: the base of skills that do the work themselves, one ``execute`` per tick."""

from __future__ import annotations

import time
from typing import Any

import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import SkillCore, State
from skiros2_common.core.world_element import Element


class PrimitiveBase(SkillCore):
    """A leaf skill. Override ``createDescription`` (calling ``setDescription``), ``onStart``,
    ``execute``, ``onPreempt``, ``onEnd`` as needed; read and write ``self.params``.

    After each tick, Element params changed during it are written to the world model: elements
    with an id are updated, new (abstract) ones are added and replaced by the added element.
    """

    def init(self, wmi: Any, _: Any = None) -> bool:
        """Builds the description and calls ``onInit``; returns False when ``onInit`` refuses."""
        self._wmi = wmi
        self.createDescription()
        self.generateDefParams()
        self.generateDefConditions()
        self.modifyDescription(self)
        ok = self.onInit()
        self._setState(State.Idle)
        return ok is not False

    def onInit(self) -> bool | None:
        """Override: one-time set-up when the skill manager loads the primitive; False refuses loading."""
        return True

    def tick(self) -> State:
        """Runs one ``execute`` and returns the new state.

        Raises:
            ValueError: ``execute`` did not return a State.
        """
        if self._state != State.Running:
            log.error(self._label or self._type, f"tick while {self._state.name}: start the skill first")
            return State.Failure
        started = time.time()
        self._tick_keeper.tic()
        state = self.execute()
        if not isinstance(state, State):
            raise ValueError(f"{self._label}.execute() returned {state!r}, not a State; return self.step(), "
                             "self.success() or self.fail(msg, code)")
        self._setState(state)
        self._sync_changed_elements(started)
        if state in (State.Success, State.Failure):
            self.end()
        self._tick_keeper.toc()
        return self._state

    def _sync_changed_elements(self, since: float) -> None:
        if self._wmi is None:
            return
        for param in self._params._params.values():  # getElementParams() without building a dict: every tick
            if param._data_type is not Element and not issubclass(Element, param._data_type):
                continue
            first = param.value
            if first is None or not first.id:
                continue
            if not (param.hasChanges(since, tolerance=0) or any(e.getLastUpdate() > since for e in param.values)):
                continue
            for i, e in enumerate(param.values):
                if e.id:
                    self._wmi.update_element(e)
                else:
                    added = self._wmi.add_element(e)
                    if isinstance(added, Element):
                        param.values[i] = added
