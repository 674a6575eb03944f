"""The skill tree model: tree nodes (SkillInterface), compound skills (SkillBase), the nodes placed in a tree
(SkillWrapper, Root, Skill).

Skill libraries import from here, as they did from the original SkiROS2::

    from skiros2_skill.core.skill import SkillDescription, SkillBase, SkillWrapper, State, ParamOptions, \\
        ParamTypes, Element, Serial, SerialStar, Sequential, Selector, SelectorStar, ParallelFf, ParallelFs, NoFail

A compound skill subclasses SkillBase, names its description in ``createDescription`` and builds its subtree in
``expand(skill)`` on the node it is given::

    class pick_and_place(SkillBase):
        def createDescription(self):
            self.setDescription(PickAndPlace(), self.__class__.__name__)

        def expand(self, skill):
            skill.setProcessor(SerialStar())
            skill(
                self.skill("Pick", "", remap={"Object": "Part"}),
                self.skill("Place", "", specify={"Force": 2.0}),
            )

How trees are executed (start phase, tick phase, preemption, the blackboard) is in ``engine.py``; this module is
the data model only.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from typing import Any

import skiros2_common.core.conditions as cond
import skiros2_common.tools.logger as log
from skiros2_common.core.abstract_skill import ParamOptions, SkillCore, SkillDescription, State  # noqa: F401
from skiros2_common.core.conditions import ConditionBase
from skiros2_common.core.params import Param, ParamHandler, ParamTypes  # noqa: F401
from skiros2_common.core.primitive import PrimitiveBase  # noqa: F401
from skiros2_common.core.utils import with_prefix
from skiros2_common.core.vocabulary import Progress
from skiros2_common.core.world_element import Element  # noqa: F401

from .processors import *  # noqa: F401,F403  (the original re-exports its processors from here)
from .processors import NoProcessor, Processor, Sequential

_FINISHED = (State.Success, State.Failure)


def normalise_skill_type(stype: str) -> str:
    """The skill type as registered: ``"skiros:X"`` stays, ``":X"`` and ``"X"`` become ``"skiros:X"``.

    Other prefixes (``"xyz:X"``) are kept as they are.
    """
    return stype if "skiros:" in stype else with_prefix(stype)


class SkillInterface(SkillCore):
    """A node of a skill tree: children, a processor that runs them, and parameter remaps.

    The node DSL: ``node(child1, child2)`` adds children and returns the node; ``addChild``, ``last``,
    ``popChild``, ``setProcessor``, ``remap``, ``specifyParamDefault``, ``addPreCondition``, ``parent``.

    Args:
        children_processor: the processor (default Sequential, i.e. SerialStar).
    """

    _children: list[SkillInterface]
    _parent: SkillInterface | None
    _children_processor: Processor
    _remaps: dict[str, str]
    _remaps_version: int
    _behaviour: Any

    def __init__(self, children_processor: Processor | None = None) -> None:
        super().__init__()
        self._children = []
        self._parent = None
        self._children_processor = children_processor if children_processor is not None else Sequential()
        self._remaps = {}
        self._remaps_version = 0
        self._behaviour = None

    @property
    def behaviour(self) -> Any:
        """The py_trees behaviour of this node in its task (set by the engine), or None."""
        return self._behaviour

    @behaviour.setter
    def behaviour(self, behaviour: Any) -> None:
        self._behaviour = behaviour

    # --- tree -----------------------------------------------------------------------------------
    @property
    def parent(self) -> SkillInterface | None:
        """The parent node, or None for a root."""
        return self._parent

    def setParent(self, parent: SkillInterface | None) -> None:
        self._parent = parent

    def getParent(self) -> SkillInterface | None:
        return self._parent

    @property
    def children(self) -> list[SkillInterface]:
        """The child nodes (the list itself)."""
        return self._children

    def hasChildren(self) -> bool:
        return bool(self._children)

    def addChild(self, child: SkillInterface | list | tuple, latch: bool = False) -> SkillInterface:
        """Adds a child node (or a list of them); the node's remaps apply to it. Returns self."""
        if isinstance(child, (list, tuple)):
            for c in child:
                self.addChild(c, latch)
            return self
        if not isinstance(child, SkillInterface):
            raise TypeError(f"{self.printInfo()}: a child must be a skill node (SkillWrapper, Skill, ...), "
                            f"got {child!r}")
        child.setParent(self)
        for initial_key, target_key in self._remaps.items():
            child.remap(initial_key, target_key)
        self._children.append(child)
        return self

    def __call__(self, *children: SkillInterface) -> SkillInterface:
        """``node(a, b, c)`` adds the children in order and returns the node."""
        for c in children:
            self.addChild(c)
        return self

    def last(self) -> SkillInterface:
        """The last child."""
        return self._children[-1]

    def popChild(self) -> SkillInterface:
        """Removes and returns the last child."""
        child = self._children.pop()
        child.setParent(None)
        return child

    def clearChildren(self) -> None:
        """Removes every child."""
        for c in self._children:
            c.setParent(None)
        self._children = []

    # --- processor ------------------------------------------------------------------------------
    @property
    def processor(self) -> Processor:
        return self._children_processor

    def setProcessor(self, processor: Processor) -> None:
        """Sets how the children run (Serial, SerialStar, ParallelFf, NoFail(...), ...)."""
        if not isinstance(processor, Processor):
            raise TypeError(f"{self.printInfo()}: setProcessor needs a processor (SerialStar(), ...), got {processor!r}")
        self._children_processor = processor

    # --- parameters and conditions --------------------------------------------------------------
    @property
    def remaps(self) -> dict[str, str]:
        """The remaps of this node: original key -> blackboard key (chains collapsed)."""
        return dict(self._remaps)

    def remap(self, initial_key: str, target_key: str) -> None:
        """Renames the parameter ``initial_key`` to ``target_key`` on this node and its whole subtree.

        The node reads and writes the blackboard under ``target_key``; conditions follow. The remap is recorded
        and applied to children added later. Chains collapse (a->b then b->c makes a->c). Remapping onto a key
        the node already has is refused with an error log.
        """
        for child in self._children:
            child.remap(initial_key, target_key)
        if initial_key == target_key:
            return
        if initial_key in self._params and target_key in self._params:
            log.error("remap", f"{self.printInfo()}: cannot remap '{initial_key}' onto the existing parameter "
                               f"'{target_key}'. Remap ignored.")
            return
        if initial_key in self._params:
            self._params.remap(initial_key, target_key)
            for c in (*self._pre_conditions, *self._hold_conditions, *self._post_conditions):
                c.remap(initial_key, target_key)
            if initial_key in self._param_options:
                self._param_options[target_key] = self._param_options.pop(initial_key)
        for k, v in list(self._remaps.items()):
            if v == initial_key:
                self._remaps[k] = target_key
        self._remaps.setdefault(initial_key, target_key)
        self._remaps_version += 1

    def _remap_condition(self, condition: ConditionBase) -> ConditionBase:
        for initial_key, target_key in self._remaps.items():
            condition.remap(initial_key, target_key)
        return condition

    def addPreCondition(self, condition: ConditionBase, modify_description: bool = False) -> None:
        """Adds a pre condition to this node (and, with modify_description, to its description)."""
        self._pre_conditions.append(condition)
        if modify_description and self._description is not None:
            self._description.addPreCondition(condition)

    def addHoldCondition(self, condition: ConditionBase, modify_description: bool = False) -> None:
        self._hold_conditions.append(condition)
        if modify_description and self._description is not None:
            self._description.addHoldCondition(condition)

    def addPostCondition(self, condition: ConditionBase, modify_description: bool = False) -> None:
        self._post_conditions.append(condition)
        if modify_description and self._description is not None:
            self._description.addPostCondition(condition)

    # --- execution (called by the engine) -------------------------------------------------------
    def execute(self) -> State | None:  # type: ignore[override]
        """The node's own work after its children finished; None: the children's result is the node's."""
        return None

    def tick(self) -> State:
        """The node's own tick, after its children finished. The engine has set the state to their result."""
        self._tick_keeper.tic()
        state = self.execute()
        if state is None:
            state = self._state
        elif not isinstance(state, State):
            raise ValueError(f"{self.printInfo()}.execute() returned {state!r}; return None (follow the children), "
                             "self.step(), self.success() or self.fail(msg, code)")
        if state is not self._state:
            self._setState(state)
        if state in _FINISHED:
            self.end()
        self._tick_keeper.toc()
        return self._state

    def printInfo(self, verbose: bool = False) -> str:
        return f"{self._type}:{self.label}" + (("\n" + self._params.printState()) if verbose else "")


class Skill(SkillInterface):
    """A generic node that only runs its children with a processor (type ``:Skill``, label = the symbol)."""

    def __init__(self, name: str, processor: Processor | None = None, wmi: Any = None) -> None:
        super().__init__(processor)
        self._type = ":Skill"
        self._label = name
        self._wmi = wmi
        self._setState(State.Idle)


class Root(SkillInterface):
    """The root of a task (type ``:Root``, processor Sequential). Its end progress is ("End", 1) or ("End", -1)."""

    def __init__(self, name: str = "root", wmi: Any = None) -> None:
        super().__init__(Sequential())
        self._type = ":Root"
        self._label = name
        self._wmi = wmi
        self._setState(State.Idle)

    def execute(self) -> State:
        if self._state == State.Success:
            self._setProgress("End", Progress.END)
        elif self._state == State.Failure:
            self._setProgress("End", -Progress.END)
        return self._state


def _is_generated_post(condition: ConditionBase) -> bool:
    """The ``Has<key>`` post conditions generateDefConditions adds to implementations (export only)."""
    return isinstance(condition, cond.ConditionGenerate) and condition.label == "Has" + condition.subject_key


class SkillWrapper(SkillInterface):
    """The node placed in a tree for a skill: it holds a copy of the skill's description and runs an
    implementation instance (a PrimitiveBase or SkillBase) assigned by the instanciator at start.

    Its parameters are keyed by blackboard key (remaps applied); the instance keeps the description's keys.
    Before each call into the instance the wrapper pushes its values into it, afterwards it takes the values,
    state and progress back.

    Args:
        ptype: the skill type, e.g. ``"skiros:Wait"``.
        plabel: the implementation wanted (e.g. ``"wait"``), or ``""`` for any implementation.
        instanciator: the SkillInstanciator that provides the description and, at start, an instance.
    """

    _instance: Any  # a PrimitiveBase or SkillBase, None until one is assigned
    _impl_added: list[tuple[Any, Any]]
    _expanded_by: type | None
    _pairs: list[tuple[str, str]] | None
    _pairs_key: tuple[int, int, int] | None

    def __init__(self, ptype: str, plabel: str = "", instanciator: Any = None) -> None:
        super().__init__(NoProcessor())
        self._type = ptype
        self._label = plabel
        self._instance = None
        self._instanciator = instanciator
        self._impl_added = []  # (list, item) added for the current implementation class
        self._expanded_by = None
        self._pairs = None
        self._pairs_key = None
        self._setState(State.Idle)
        if instanciator is not None:
            instanciator.assign_description(self)

    # --- identity -------------------------------------------------------------------------------
    @property
    def label(self) -> str:
        """The implementation label: the assigned instance's, else the requested one ("" = any)."""
        return self._instance.label if self._instance is not None else self._label

    @label.setter
    def label(self, label: str) -> None:
        self._label = label

    @property
    def requested_label(self) -> str:
        """The implementation asked for at construction ("" = any implementation)."""
        return self._label

    @property
    def instanciator(self) -> Any:
        return self._instanciator

    def setDescription(self, description: SkillDescription, label: str = "") -> None:  # type: ignore[override]
        SkillCore.setDescription(self, description, label or self._label)
        self._impl_added = []
        self._pairs = None

    # --- instance -------------------------------------------------------------------------------
    @property
    def instance(self) -> SkillCore | None:
        return self._instance

    def hasInstance(self) -> bool:
        return self._instance is not None

    def getInstance(self) -> SkillCore | None:
        return self._instance

    def hasIdleInstance(self) -> bool:
        return self._instance is not None and self._instance.state != State.Running

    def setInstance(self, instance: SkillCore) -> None:
        """Makes ``instance`` the implementation this node runs.

        When the implementation class changes, the conditions and parameters the previous implementation added
        are removed and the new one's are added: those its ``modifyDescription(node)`` adds and the pre, hold and
        post conditions its own description adds to the skill's (keys remapped like the node's).
        """
        if instance is self._instance:
            return
        previous = self._instance
        self._instance = instance
        self._pairs = None
        if previous is not None and type(previous) is type(instance):
            return
        self._remove_implementation_additions()
        self._add_implementation_additions(instance)
        if isinstance(instance, SkillBase):
            self._children_processor = instance.processor

    def _remove_implementation_additions(self) -> None:
        for container, item in self._impl_added:
            if container is self._params:
                container.removeParam(item)
            elif item in container:
                container.remove(item)
        self._impl_added = []

    def _add_implementation_additions(self, instance: SkillCore) -> None:
        added: list[tuple[Any, Any]] = []
        lists = (self._pre_conditions, self._hold_conditions, self._post_conditions)
        keys_before = set(self._params.keys())
        counts_before = [len(lst) for lst in lists]
        instance.modifyDescription(self)
        for key in [k for k in self._params.keys() if k not in keys_before]:
            target = self._remaps.get(key, key)
            if target != key and target not in self._params:
                self._params.remap(key, target)
                key = target
            added.append((self._params, key))
        for lst, count in zip(lists, counts_before, strict=True):
            for c in lst[count:]:
                self._remap_condition(c)
                added.append((lst, c))
        description = instance.description
        if description is not None:
            theirs = (instance.pre_conditions, instance.hold_conditions, instance.post_conditions)
            described = (description.pre_conditions, description.hold_conditions, description.post_conditions)
            for mine, own, base in zip(lists, theirs, described, strict=True):
                for c in own[len(base):]:
                    if mine is self._post_conditions and _is_generated_post(c):
                        continue
                    c = self._remap_condition(copy.deepcopy(c))
                    if all(k in self._params for k in c.getKeys()) and not any(c.isEqual(o) for o in mine):
                        mine.append(c)
                        added.append((mine, c))
        self._impl_added = added

    # --- parameter exchange with the instance ---------------------------------------------------
    def key_pairs(self) -> list[tuple[str, str]]:
        """``[(instance key, node key)]`` of the parameters the node and its instance share (the node's keys are
        remapped), recomputed when the remaps or either parameter set change."""
        # hot path: per node per tick. Public accessors here cost the engine's loop +14%: 95,551 -> 108,656
        # instructions per node per tick (bench_instructions)
        key = (self._remaps_version, len(self._params._params), len(self._instance._params._params))
        if self._pairs_key != key or self._pairs is None:
            mine = self._params._params
            self._pairs = [(k, self._remaps.get(k, k)) for k in self._instance._params._params
                           if self._remaps.get(k, k) in mine]
            self._pairs_key = key
        return self._pairs

    def _push(self) -> None:
        """Wrapper values -> instance (value lists are shared, as in the original)."""
        # hot path: per node per tick. Public accessors here cost the engine's loop +14%: 95,551 -> 108,656
        # instructions per node per tick (bench_instructions)
        theirs = self._instance._params._params
        mine = self._params._params
        for ik, wk in self.key_pairs():
            dst, src = theirs[ik], mine[wk]
            if dst._data_type is src._data_type:
                dst._values = src._values
            else:
                dst.setValues(list(src._values))

    def _pull(self) -> None:
        """Instance values, state and progress -> wrapper."""
        # hot path: per node per tick. Public accessors here cost the engine's loop +14%: 95,551 -> 108,656
        # instructions per node per tick (bench_instructions)
        inst = self._instance
        theirs = inst._params._params
        mine = self._params._params
        for ik, wk in self.key_pairs():
            dst, src = mine[wk], theirs[ik]
            if dst._data_type is src._data_type:
                dst._values = src._values
            else:
                dst.setValues(list(src._values))
        if self._state is not inst._state:
            self._setState(inst._state)
        self._progress_code = inst._progress_code
        self._progress_msg = inst._progress_msg

    def pushParamsToInstance(self) -> None:
        """Gives the instance this node's current values (e.g. before ``expand``)."""
        self._push()

    # --- life cycle (called by the engine) ------------------------------------------------------
    def reset(self) -> None:
        if self._instance is not None:
            self._instance.reset()
        SkillCore.reset(self)

    def start(self, params: ParamHandler | Mapping[str, Param] | None = None) -> State:
        if params is not None:
            self.specifyParams(params, False)
        self._time_keeper.reset()
        self._tick_keeper.reset()
        self._push()
        self._instance.start()
        self._pull()
        return self._state

    def tick(self) -> State:
        # hot path: per node per tick. Public accessors here cost the engine's loop +14%: 95,551 -> 108,656
        # instructions per node per tick (bench_instructions)
        self._tick_keeper.tic()
        self._push()
        inst = self._instance
        if isinstance(inst, SkillInterface) and inst._state is not self._state:
            inst._setState(self._state)  # a compound's instance follows its children's result
        inst.tick()
        self._pull()
        self._tick_keeper.toc()
        return self._state

    def preempt(self) -> State:
        if self._instance is None or self._state != State.Running:
            return self._state
        self._push()
        self._instance.preempt()
        self._pull()
        return self._state

    def expandInstance(self) -> bool:
        """Builds the subtree of a compound implementation on this node (``instance.expand(self)``).

        Done when the node has no subtree from this implementation class yet, or always with ``expand_on_start``;
        children added by hand (not by an expand) are kept and nothing is expanded. Returns True if it expanded.
        """
        inst = self._instance
        if not isinstance(inst, SkillBase):
            return False
        cls = type(inst)
        if self._expanded_by is cls and not inst.expand_on_start:
            return False
        if self._expanded_by is None and self._children:
            return False
        if self._expanded_by is not None or inst.expand_on_start:
            self.clearChildren()
            self._children_processor = inst.processor
        self._push()
        inst.expand(self)
        self._expanded_by = cls
        return True


class SkillBase(SkillInterface):
    """Base of compound skills: override ``createDescription`` (calling ``setDescription``) and ``expand(skill)``.

    ``expand`` builds the subtree on the node it gets (not on self): ``skill.setProcessor(...)`` and
    ``skill(self.skill(...), ...)``. ``self.params`` holds the node's current values when expand runs. A compound
    may override ``onStart``, ``execute`` (None follows the children), ``onPreempt`` and ``onEnd``; with
    ``self.expand_on_start = True`` (in ``createDescription``; the original's ``self._expand_on_start = True`` is the
    same switch) the subtree is rebuilt at every start.
    """

    def __init__(self) -> None:
        super().__init__(Sequential())

    def init(self, wmi: Any, instanciator: Any = None) -> bool:
        """Builds the description (called once by the instanciator). Returns True."""
        self._wmi = wmi
        self._instanciator = instanciator
        self.createDescription()
        self.generateDefParams()
        self._setState(State.Idle)
        self.generateDefConditions()
        self.modifyDescription(self)
        return True

    @property
    def instanciator(self) -> Any:
        return self._instanciator

    def expand(self, skill: SkillInterface) -> None:
        """Override: build the subtree on the node ``skill``."""
        raise NotImplementedError(f"{self.__class__.__name__} is a SkillBase and must implement expand(skill)")

    def skill(self, stype: str | Processor, slabel: str = "", remap: Mapping[str, str] | None = None,
              specify: Mapping[str, Any] | None = None,
              preconditions: Iterable[ConditionBase] | None = None) -> SkillInterface:
        """A child node for ``expand``.

        Args:
            stype: a skill type (``"Pick"``, ``":Pick"`` and ``"skiros:Pick"`` are the same), or a processor
                instance (``SerialStar()``...) for a generic node labelled with its symbol.
            slabel: the implementation wanted, ``""`` for any.
            remap: ``{child key: blackboard key}``.
            specify: ``{key: value}``: value *and default* (so the blackboard does not override it).
            preconditions: extra pre conditions of the node.

        Raises:
            KeyError: no description of that type is loaded.
        """
        node: SkillInterface
        if isinstance(stype, Processor):
            node = self.getNode(stype)
        elif isinstance(stype, str):
            node = SkillWrapper(normalise_skill_type(stype), slabel, self._instanciator)
        else:
            raise TypeError(f"{self.__class__.__name__}.skill: expected a skill type or a processor, got {stype!r}")
        for k, v in (remap or {}).items():
            node.remap(k, v)
        for k, v in (specify or {}).items():
            node.specifyParamDefault(k, v)
        for c in preconditions or []:
            node.addPreCondition(c)
        return node

    def getSkill(self, stype: str | Processor, slabel: str = "") -> SkillInterface:
        """Same as ``skill(stype, slabel)``."""
        return self.skill(stype, slabel)

    def getNode(self, processor: Processor) -> Skill:
        """A generic node running its children with ``processor`` (type ``:Skill``, label = its symbol)."""
        return Skill(processor.printType(), processor, self._wmi)
