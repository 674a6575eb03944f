"""Skill descriptions (parameters and conditions) and the executable skill core (state, progress, hooks).

A library defines a description by subclassing SkillDescription and overriding
``createDescription`` (``addParam``, ``addPreCondition`` ...); an implementation subclasses
PrimitiveBase or SkillBase and calls ``self.setDescription(MyDescription(), self.__class__.__name__)``.
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Iterable, Mapping
from enum import Enum
from typing import Any

import skiros2_common.core.conditions as cond
import skiros2_common.tools.logger as log
from skiros2_common.core.conditions import ConditionBase
from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.world_element import SELF, Element
from skiros2_common.tools.id_generator import IdGen
from skiros2_common.tools.time_keeper import TimeKeeper

State = Enum("State", "Success Failure Running Idle Uninitialized")
"""Skill states; values 1-4 are SkillProgress.SUCCESS/FAILURE/RUNNING/IDLE."""

ParamOptions = Enum("ParamOptions", "Consume Output Unspecify Lock RespectType")
"""Options of Element params: each adds conditions (see SkillDescription.addParam)."""


class SkillDescription:
    """A skill's type, parameters and pre/hold/post conditions; no behaviour.

    Subclass it and override ``createDescription``. The type is ``skiros:<ClassName>``.
    """

    _type: str
    _label: str
    _params: ParamHandler
    _pre_conditions: list[ConditionBase]
    _hold_conditions: list[ConditionBase]
    _post_conditions: list[ConditionBase]
    _param_options: dict[str, list[ParamOptions]]
    _available_for_planning: bool
    _wmi: Any

    def __init__(self) -> None:
        self._init_description("skiros:" + self.__class__.__name__)
        self.createDescription()
        self.generateDefParams()

    def _init_description(self, skill_type: str) -> None:
        self._type = skill_type
        self._label = ""
        self._params = ParamHandler()
        self._pre_conditions = []
        self._hold_conditions = []
        self._post_conditions = []
        self._param_options = {}
        self._available_for_planning = True
        self._wmi = None

    # --- identity -------------------------------------------------------------------------------
    @property
    def type(self) -> str:
        return self._type

    @property
    def label(self) -> str:
        return self._label

    @label.setter
    def label(self, label: str) -> None:
        self._label = label

    @property
    def params(self) -> ParamHandler:
        return self._params

    @property
    def wmi(self) -> Any:
        """The world model interface the skill works with (None until it is given one)."""
        return self._wmi

    @wmi.setter
    def wmi(self, wmi: Any) -> None:
        self._wmi = wmi

    @property
    def pre_conditions(self) -> list[ConditionBase]:
        """The pre conditions (the list itself)."""
        return self._pre_conditions

    @property
    def hold_conditions(self) -> list[ConditionBase]:
        """The hold conditions (the list itself)."""
        return self._hold_conditions

    @property
    def post_conditions(self) -> list[ConditionBase]:
        """The post conditions (the list itself)."""
        return self._post_conditions

    @property
    def param_options(self) -> dict[str, list[ParamOptions]]:
        """Key -> the ParamOptions given to that parameter (the dict itself; see :meth:`paramOptions`)."""
        return self._param_options

    @property
    def available_for_planning(self) -> bool:
        return self._available_for_planning

    def setAvailableForPlanning(self, available: bool = True) -> None:
        """Whether the task planner may use this skill."""
        self._available_for_planning = available

    # --- definition -----------------------------------------------------------------------------
    def createDescription(self) -> None:
        """Override: add the parameters and conditions."""

    def addParam(self, key: str, value: Any, param_type: ParamTypes | int,
                 options: ParamOptions | Iterable[ParamOptions] | str | None = None, description: str = "") -> None:
        """Adds a parameter.

        Args:
            key: parameter name.
            value: default value, list, type, or an Element template.
            param_type: ParamTypes.Required, Optional or Inferred.
            options: ParamOptions for Element params: Consume (post: the element is gone),
                Unspecify (post: the param is unset), Lock (the element's skiros:StateProperty is Idle
                before and after, Busy while running), RespectType (pre: the element's type is the
                template's or a subclass).
            description: free text.
        """
        if isinstance(options, str):
            description = description or options
            options = None
        options = [options] if isinstance(options, ParamOptions) else list(options or [])
        param = self._params.addParam(key, value, param_type, description)
        self._param_options[key] = options
        if not param.dataTypeIs(Element):
            return
        for option in options:
            if option == ParamOptions.Consume:
                self.addPostCondition(cond.ConditionGenerate("Consume" + key, key, False))
            elif option == ParamOptions.Unspecify:
                self.addPostCondition(cond.ConditionIsSpecified("Unset" + key, key, False))
            elif option == ParamOptions.Lock:
                self.addPreCondition(self.getPropCond(key + "Idle", "skiros:StateProperty", key, "=", "Idle", True))
                self.addHoldCondition(self.getPropCond(key + "Busy", "skiros:StateProperty", key, "=", "Idle", False))
                self.addPostCondition(self.getPropCond(key + "Idle", "skiros:StateProperty", key, "=", "Idle", True))
            elif option == ParamOptions.RespectType and param.default is not None:
                self.addPreCondition(cond.ConditionOnType(key + "OfType", key, param.default.type))

    def paramOptions(self, key: str) -> list[ParamOptions]:
        """The ParamOptions given to ``key``."""
        return self._param_options.get(key, [])

    def addPreCondition(self, condition: ConditionBase) -> None:
        self._pre_conditions.append(condition)

    def addHoldCondition(self, condition: ConditionBase) -> None:
        self._hold_conditions.append(condition)

    def addPostCondition(self, condition: ConditionBase) -> None:
        self._post_conditions.append(condition)

    # --- condition factories (argument order as in the original) ---------------------------------
    def getRelationCond(self, clabel: str, olabel: str, subj: str, obj: str, desired_state: bool) -> cond.ConditionRelation:
        return cond.ConditionRelation(clabel, olabel, subj, obj, desired_state)

    def getAbstractRelationCond(self, clabel: str, olabel: str, subj: str, obj: str,
                                desired_state: bool) -> cond.AbstractConditionRelation:
        return cond.AbstractConditionRelation(clabel, olabel, subj, obj, desired_state)

    def getPropCond(self, clabel: str, olabel: str, subj: str, operator: str, value: Any,
                    desired_state: bool) -> cond.ConditionProperty:
        return cond.ConditionProperty(clabel, olabel, subj, operator, value, desired_state)

    def getHasPropCond(self, clabel: str, olabel: str, subj: str, desired_state: bool) -> cond.ConditionHasProperty:
        return cond.ConditionHasProperty(clabel, olabel, subj, desired_state)

    def getIsSpecifiedCond(self, clabel: str, subj: str, desired_state: bool) -> cond.ConditionIsSpecified:
        return cond.ConditionIsSpecified(clabel, subj, desired_state)

    def getGenerateCond(self, clabel: str, subj: str, desired_state: bool) -> cond.ConditionGenerate:
        return cond.ConditionGenerate(clabel, subj, desired_state)

    def getOnTypeCond(self, clabel: str, subj: str, value: str) -> cond.ConditionOnType:
        return cond.ConditionOnType(clabel, subj, value)

    def getOrCond(self, desired_state: bool) -> cond.ConditionOr:
        return cond.ConditionOr(desired_state)

    def generateDefParams(self) -> None:
        """Adds the implicit ``Robot`` param (an inferred sumo:Agent) unless there is one."""
        if not self._params.hasParam("Robot"):
            self._params.addParam("Robot", Element("sumo:Agent"), ParamTypes.Inferred)

    def generateDefConditions(self) -> None:
        """Adds, for every Optional Element param, the post condition that it is set."""
        for key, param in self._params.getParamMapFiltered(ParamTypes.Optional).items():
            if not param.dataTypeIs(Element):
                continue
            c = cond.ConditionGenerate("Has" + key, key, True)
            if not any(c.isEqual(o) or c.hasConflict(o) for o in self._post_conditions):
                self.addPostCondition(c)

    # --- access ---------------------------------------------------------------------------------
    def getDescription(self) -> tuple[str, ParamHandler, list[ConditionBase], list[ConditionBase],
                                      list[ConditionBase]]:
        """(type, params, pre, hold, post)."""
        return self._type, self._params, self._pre_conditions, self._hold_conditions, self._post_conditions

    def setDescription(self, stype: str, params: ParamHandler, pre_conditions: list[ConditionBase],
                       hold_conditions: list[ConditionBase], post_conditions: list[ConditionBase]) -> None:
        """Sets type, params (a ParamHandler) and condition lists, as returned by ``getDescription``."""
        self._type = stype
        self._params = params
        self._pre_conditions = pre_conditions
        self._hold_conditions = hold_conditions
        self._post_conditions = post_conditions

    def getModifiedParams(self) -> dict[str, Param]:
        """The params whose values differ from their defaults."""
        return {k: p for k, p in self._params.items() if not p.hasDefaultValues()}

    def getOutputParams(self) -> dict[str, Param]:
        """The Optional params (those a skill may fill)."""
        return self._params.getParamMapFiltered(ParamTypes.Optional)

    def printConditions(self) -> str:
        lines = []
        for name, conds in (("Pre", self._pre_conditions), ("Hold", self._hold_conditions),
                            ("Post", self._post_conditions)):
            lines += [f"{name}: {c.getDescription()}" for c in conds]
        return "\n".join(lines)

    def printInfo(self, verbose: bool = False) -> str:
        text = f"{self._type}:{self._label}"
        if verbose:
            text += "\n" + self._params.printState() + "\n" + self.printConditions()
        return text

    def toElement(self) -> Element:
        """The skill as a world element, with its Element params and its conditions as local relations."""
        e = Element(self._type, self._label)
        e.setProperty("skiros:AvailableForPlanning", self._available_for_planning)
        for param in self._params.values():
            if param.dataTypeIs(Element):
                e.addRelation(SELF, "skiros:hasParam", param.toElement())
        for pred, conds in (("skiros:hasPreCondition", self._pre_conditions),
                            ("skiros:hasHoldCondition", self._hold_conditions),
                            ("skiros:hasPostCondition", self._post_conditions)):
            for c in conds:
                e.addRelation(SELF, pred, c.toElement())
        return e

    def __repr__(self) -> str:
        return self.printInfo()


class SkillCore(SkillDescription):
    """State, progress and life cycle shared by primitives and compound skills.

    Return helpers for ``execute``: ``step``, ``success``, ``fail``; for ``onStart``: ``startError``.
    """

    _description: SkillDescription | None
    _instanciator: Any

    gen_id = IdGen()

    def __init__(self) -> None:
        self._id = SkillCore.gen_id.getId()
        self._init_description("")
        self._description = None
        self._instanciator = None
        self._state = State.Uninitialized
        self._state_change = threading.Condition()
        self._progress_code = 0
        self._progress_msg = ""
        self._time_keeper = TimeKeeper()
        self._tick_keeper = TimeKeeper()
        self._expand_on_start = False

    # --- identity and progress ------------------------------------------------------------------
    @property
    def id(self) -> int:
        return self._id

    @property
    def description(self) -> SkillDescription | None:
        return self._description

    @property
    def state(self) -> State:
        """The State; setting it wakes up :meth:`waitState`."""
        return self._state

    @state.setter
    def state(self, state: State) -> None:
        self._setState(state)

    @property
    def progress_code(self) -> int:
        return self._progress_code

    @progress_code.setter
    def progress_code(self, code: int) -> None:
        self._progress_code = code

    @property
    def progress_msg(self) -> str:
        return self._progress_msg

    @progress_msg.setter
    def progress_msg(self, msg: str) -> None:
        self._progress_msg = str(msg)

    @property
    def progress_time(self) -> float:
        """Seconds since the skill started."""
        return self._time_keeper.time_from_start()

    @property
    def progress_period(self) -> float:
        """Mean duration of the last (up to 10) ticks, in seconds."""
        return self._tick_keeper.get_avg_time(10)

    @property
    def expand_on_start(self) -> bool:
        """A compound skill (SkillBase) with this true builds its subtree again at every start of its node (a
        subtree that depends on the parameters); false (default): once per node and implementation class. The
        original's attribute ``_expand_on_start`` is the same switch."""
        return self._expand_on_start

    @expand_on_start.setter
    def expand_on_start(self, rebuild: bool) -> None:
        self._expand_on_start = bool(rebuild)

    def _setState(self, state: State) -> None:
        with self._state_change:
            self._state = state
            self._state_change.notify_all()

    def _setProgress(self, msg: str, code: int | None = None) -> None:
        if code is None:
            code = self._progress_code + 1
        self._progress_code = code
        self._progress_msg = str(msg)

    def hasState(self, state: State) -> bool:
        return self._state == state

    def getState(self) -> State:
        return self._state

    def waitState(self, state: State, isset: bool = True, timeout: float | None = None) -> bool:
        """Blocks until the state is (or, isset False, is no longer) ``state``; False on timeout."""
        with self._state_change:
            return self._state_change.wait_for(lambda: (self._state == state) == isset, timeout)

    # --- description ------------------------------------------------------------------------------
    def setDescription(self, description: SkillDescription, label: str = "") -> None:  # type: ignore[override]
        """Takes type, params and conditions from a SkillDescription instance."""
        self._description = description
        self._type = description.type
        self._label = label or description.label
        self._params = ParamHandler(description.params.getCopy())
        self._pre_conditions = copy.deepcopy(description._pre_conditions)
        self._hold_conditions = copy.deepcopy(description._hold_conditions)
        self._post_conditions = copy.deepcopy(description._post_conditions)
        self._param_options = dict(description._param_options)
        self._available_for_planning = description._available_for_planning

    def modifyDescription(self, skill: Any) -> None:
        """Override: add params or conditions to the tree node ``skill`` that runs this implementation."""

    def specifyParam(self, key: str, values: Any) -> None:
        self._params.specify(key, values)

    def specifyParamDefault(self, key: str, values: Any) -> None:
        self._params.specifyDefault(key, values)

    def specifyParams(self, params: ParamHandler | Mapping[str, Param], keep_default: bool = True) -> None:
        self._params.specifyParams(params, keep_default)

    def specifyParamsDefault(self, params: ParamHandler | Mapping[str, Param]) -> None:
        self._params.specifyParamsDefault(params)

    # --- return helpers -------------------------------------------------------------------------
    def step(self, msg: str = "") -> State:
        """Still running; progress code +1."""
        assert isinstance(msg, str), "step: the message must be a str"
        self._setProgress(msg)
        return State.Running

    def success(self, msg: str = "") -> State:
        """Done with success; progress code +1."""
        assert isinstance(msg, str), "success: the message must be a str"
        self._setProgress(msg)
        return State.Success

    def fail(self, msg: str, code: int) -> State:
        """Done with failure; the progress code is made negative."""
        assert isinstance(msg, str), "fail: the message must be a str"
        assert isinstance(code, int), "fail: the code must be an int"
        self._setProgress(msg, -abs(code) if code else -1)
        return State.Failure

    def startError(self, msg: str, code: int) -> bool:
        """For ``onStart``: records the failure and returns False."""
        self.fail(msg, code)
        return False

    # --- life cycle -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to Idle with default params and progress."""
        self.onReset()
        self._params.setDefault()
        self._time_keeper.reset()
        self._tick_keeper.reset()
        self._setProgress("", 0)
        self._setState(State.Idle)

    def start(self, params: ParamHandler | Mapping[str, Param] | None = None) -> State:
        """Runs ``onStart``: Running on True, Failure on False."""
        if params is not None:
            self.specifyParams(params, False)
        self._time_keeper.reset()
        self._tick_keeper.reset()
        if self.onStart() is False:
            self._setState(State.Failure)
        else:
            self._setState(State.Running)
            self._setProgress("Start", 0)
        return self._state

    def preempt(self) -> State:
        """Stops a running skill: ``onPreempt`` gives the state, then ``onEnd``."""
        if self._state == State.Running:
            state = self.onPreempt()
            if self.onEnd() is False:
                state = State.Failure
            self._setState(state)
        return self._state

    def end(self) -> State:
        """Calls ``onEnd``; False turns the state into Failure."""
        if self.onEnd() is False:
            self._setState(State.Failure)
        return self._state

    def _check(self, conditions: list[ConditionBase], code: int, verbose: bool) -> list[str]:
        failed_keys, messages = [], []
        for c in conditions:
            if not c.evaluate(self._params, self._wmi):
                messages.append(f"{c.getDescription()} Check failed.")
                failed_keys += c.getKeys()
                if verbose:
                    log.error(self._label or self._type, f"{c.getDescription()} Check failed.")
        if messages:
            self._setProgress(" ".join(messages), code)
        return failed_keys

    def checkPreCond(self, verbose: bool = False) -> list[str]:
        """Keys of the params in failing pre conditions (progress code -1 on failure)."""
        return self._check(self._pre_conditions, -1, verbose)

    def checkHoldCond(self, verbose: bool = False) -> list[str]:
        """Keys of the params in failing hold conditions (progress code -2 on failure)."""
        return self._check(self._hold_conditions, -2, verbose)

    def checkPostCond(self, verbose: bool = False) -> list[str]:
        """Keys of the params in failing post conditions (progress code -3 on failure)."""
        return self._check(self._post_conditions, -3, verbose)

    # --- hooks ----------------------------------------------------------------------------------
    def onReset(self) -> None:
        """Override: called by reset."""

    def onStart(self) -> bool | None:
        """Override: called at start; return False (or startError(...)) to fail."""
        return True

    def execute(self) -> State:
        """Override: one tick of work; return step/success/fail(...)."""
        return self.success()

    def onPreempt(self) -> State:
        """Override: stop the work; the returned state is the skill's."""
        self._setProgress("Preempted", -1)
        return State.Failure

    def onEnd(self) -> bool | None:
        """Override: called after the last execute and after preemption; False fails the skill."""
        return True
