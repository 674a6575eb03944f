"""Skill parameters (Param), their kinds (ParamTypes) and the key-to-parameter map (ParamHandler).

The ParamHandler's ``merge`` and ``specifyParams`` are the blackboard rules of the skill engine:
see the package README for how values flow between skills.
"""

from __future__ import annotations

import copy
from collections.abc import ItemsView, Iterable, Iterator, KeysView, Mapping, ValuesView
from datetime import datetime
from enum import Enum
from typing import Any

import skiros2_common.tools.logger as log
from skiros2_common.core.property import Property
from skiros2_common.core.world_element import Element

ParamTypes = Enum("ParamTypes", "Required Optional Inferred")
"""Required: must be given; Optional: may stay empty, never grounded; Inferred: grounded from the world model."""


def _as_param_type(param_type: ParamTypes | int) -> ParamTypes:
    if isinstance(param_type, ParamTypes):
        return param_type
    if isinstance(param_type, int) and 0 <= param_type <= 2:
        return ParamTypes(param_type + 1)
    raise ValueError(f"unknown parameter type {param_type!r} (use ParamTypes.Required/Optional/Inferred or 0..2)")


def _same_value(a: Any, b: Any) -> bool:
    if isinstance(a, Element) and isinstance(b, Element):
        return a is b or a.printState(verbose=True) == b.printState(verbose=True)
    return a == b


class Param(Property):
    """A skill parameter: a Property with a description, a kind (ParamTypes) and a default.

    Args:
        key: the parameter name.
        description: free text shown to users.
        value: default value, list of values, or a type (see Property).
        param_type: a ParamTypes member, or its serialized int 0..2.

    A deep copy of a Param is shallow by design, as in the original: copies share the value list
    and the Element objects in it (in-place changes are seen by every holder), while
    ``setValues``/``setDefault`` give the copy a fresh list.
    """

    def __init__(self, key: str, description: str, value: Any, param_type: ParamTypes | int) -> None:
        super().__init__(key, value)
        self._description = description
        self._param_type = _as_param_type(param_type)
        self._default = copy.deepcopy(self._values)

    def __deepcopy__(self, memo: dict) -> Param:
        return copy.copy(self)

    @property
    def description(self) -> str:
        return self._description

    @description.setter
    def description(self, text: str) -> None:
        self._description = text

    @property
    def paramType(self) -> ParamTypes:
        return self._param_type

    @paramType.setter
    def paramType(self, param_type: ParamTypes | int) -> None:
        self._param_type = _as_param_type(param_type)

    def paramTypeIs(self, param_type: ParamTypes) -> bool:
        return self._param_type == param_type

    @property
    def default(self) -> Any:
        """The first default value, or None."""
        return self._default[0] if self._default else None

    @property
    def defaults(self) -> list[Any]:
        return self._default

    def getDefaultValue(self, index: int = 0) -> Any:
        """The default value at ``index``; None when there is no default.

        Raises:
            IndexError: there are defaults, but not at ``index``.
        """
        if not self._default:
            return None
        return self._default[index]

    def getDefaultValues(self) -> list[Any]:
        return self._default

    def hasSpecifiedDefault(self) -> bool:
        """True if the parameter was given a default value (not only a type)."""
        return len(self._default) > 0

    def hasDefaultValues(self) -> bool:
        """True if the current values are the default ones (elements compared by content)."""
        return len(self._values) == len(self._default) and all(
            _same_value(v, d) for v, d in zip(self._values, self._default, strict=True))

    def makeDefault(self, values: Any) -> None:
        """Sets the values and makes them the default (a type mismatch is logged and changes nothing)."""
        if self.setValues(values):
            self._default = copy.deepcopy(self._values)

    def setDefault(self) -> None:
        """Resets the values to (a copy of) the default."""
        self._values = copy.deepcopy(self._default)
        self._touch()

    def hasChanges(self, since: datetime | float, tolerance: float = 1) -> bool:
        """True if a setter ran more than ``tolerance`` microseconds after ``since`` (a datetime, as in the
        original, or a time.time() float)."""
        if isinstance(since, datetime):
            since = since.timestamp()
        return self.last_update > since + tolerance * 1e-6

    def toElement(self) -> Element:
        """The parameter as a ``skiros:Parameter`` world element (used to register skills)."""
        e = Element("skiros:Parameter", self._key)
        e.setProperty("rdfs:comment", self._description)
        e.setProperty("skiros:ParameterType", self._param_type.value - 1)
        if self.dataTypeIs(Element):
            template = self.getDefaultValue() or self.getValue()
            e.setProperty("skiros:DataType", template.type if template is not None else "sumo:Object")
            for v in self._values:
                if v.id:
                    e.addRelation("-1", "skiros:hasValue", v.id)
        else:
            e.setProperty("skiros:DataType", self._data_type)  # the type itself: a property of that type, no value
            if self._default:
                e.setProperty("skiros:Default", list(self._default))
            if self._values:
                e.setProperty("skiros:Value", list(self._values))
        return e

class ParamHandler:
    """An ordered map from parameter key to Param, with the blackboard update rules.

    A missing key logs an error and returns None (the original's behaviour, relied on by libraries).
    """

    _params: dict[str, Param]

    def __init__(self, params: ParamHandler | Mapping[str, Param] | None = None) -> None:
        source = params._params if isinstance(params, ParamHandler) else params
        self._params = dict(source) if source else {}

    # --- map access -----------------------------------------------------------------------------
    def __getitem__(self, key: str) -> Param:
        """The Param of ``key``; an unknown key logs an error and gives None (the original's behaviour: typed as
        Param, for the libraries that index known keys)."""
        try:
            return self._params[key]
        except KeyError:
            log.error("ParamHandler", f"Param '{key}' is not in the map. Known: {list(self._params)}")
            return None  # type: ignore[return-value]

    def __setitem__(self, key: str, param: Param) -> None:
        self._params[key] = param

    def __contains__(self, key: object) -> bool:
        return key in self._params

    def __iter__(self) -> Iterator[str]:
        return iter(self._params)

    def __len__(self) -> int:
        return len(self._params)

    def keys(self) -> KeysView[str]:
        return self._params.keys()

    def values(self) -> ValuesView[Param]:
        return self._params.values()

    def items(self) -> ItemsView[str, Param]:
        return self._params.items()

    def reset(self, params: ParamHandler | Mapping[str, Param]) -> None:
        """Replaces the content with a copy of ``params`` (a dict or ParamHandler)."""
        source = params._params if isinstance(params, ParamHandler) else params
        self._params = copy.deepcopy(source)  # type: ignore[arg-type]  # a Mapping is copied as it is

    def getCopy(self) -> dict[str, Param]:
        """A dict copy (Params copied shallowly, see Param)."""
        return copy.deepcopy(self._params)

    def getParamMap(self) -> dict[str, Param]:
        return self._params

    def getParamMapFiltered(self, param_type: ParamTypes | Iterable[ParamTypes]) -> dict[str, Param]:
        """The params of one kind, or of a list of kinds."""
        kinds = param_type if isinstance(param_type, (list, tuple, set)) else [param_type]
        return {k: p for k, p in self._params.items() if p.paramType in kinds}

    def getElementParams(self) -> dict[str, Param]:
        """The params that hold a world element (a type-only Element param without value is not one)."""
        return {k: p for k, p in self._params.items() if isinstance(p.value, Element)}

    def addParam(self, key: str, value: Any, param_type: ParamTypes | int, description: str = "") -> Param:
        self._params[key] = Param(key, description, value, param_type)
        return self._params[key]

    def hasParam(self, key: str) -> bool:
        return key in self._params

    def get(self, key: str, default: Param | None = None) -> Param | None:
        """The Param of ``key``, or ``default`` (no error log, unlike ``ph[key]``)."""
        return self._params.get(key, default)

    def getParam(self, key: str) -> Param | None:
        return self[key]

    def removeParam(self, key: str) -> None:
        self._params.pop(key, None)

    # --- values ---------------------------------------------------------------------------------
    def specify(self, key: str, values: Any) -> None:
        """Sets the values of ``key`` (logged error if the key is unknown)."""
        param = self[key]
        if param is not None:
            param.setValues(values)

    def specifyDefault(self, key: str, values: Any) -> None:
        """Sets the values of ``key`` and makes them its default."""
        param = self[key]
        if param is not None:
            param.makeDefault(values)

    def isSpecified(self, key: str) -> bool:
        return key in self._params and self._params[key].isSpecified()

    def getParamValue(self, key: str) -> Any:
        param = self[key]
        return param.value if param is not None else None

    def getParamValues(self, key: str) -> list[Any] | None:
        param = self[key]
        return param.values if param is not None else None

    def setDefault(self, key: str | Iterable[str] | None = None) -> None:
        """Resets one key, a list of keys, or (None) every param to its default."""
        keys = self._params.keys() if key is None else [key] if isinstance(key, str) else key
        for k in list(keys):
            param = self[k]
            if param is not None:
                param.setDefault()

    def remap(self, old: str, new: str) -> None:
        """Renames param ``old`` to ``new`` (keeps order); refused, with an error, if ``new`` exists."""
        if old not in self._params or old == new:
            return
        if new in self._params:
            log.error("ParamHandler", f"Cannot remap '{old}' to '{new}': '{new}' is already a param. Ignored.")
            return
        self._params = {(new if k == old else k): p for k, p in self._params.items()}
        self._params[new].key = new

    # --- blackboard rules -----------------------------------------------------------------------
    def merge(self, other: ParamHandler | Mapping[str, Param]) -> dict[str, Param]:
        """This map updated with ``other``'s params: the blackboard update rule.

        Returns a new dict (a copy of this map; this map is unchanged, use ``reset`` to apply it):
        a key both have is removed when unspecified in ``other``, else gets ``other``'s values;
        a key only ``other`` has is added when specified.
        """
        theirs = other._params if isinstance(other, ParamHandler) else other
        merged = self.getCopy()
        for key, param in theirs.items():
            mine = merged.get(key)
            if mine is not None:
                if param.isSpecified():
                    if mine.dataTypeIs(param.dataType()):
                        mine.setValues(param.values)
                    else:
                        merged[key] = copy.deepcopy(param)
                else:
                    del merged[key]
            elif param.isSpecified():
                merged[key] = copy.deepcopy(param)
        return merged

    def specifyParams(self, other: ParamHandler | Mapping[str, Param], keep_default: bool = False) -> None:
        """Copies the values of the keys both maps have from ``other``.

        With ``keep_default``, a param with a specified default keeps its values, except an Element
        param whose default is abstract (no id) or holds the same elements.
        """
        theirs = other._params if isinstance(other, ParamHandler) else other
        for key, param in theirs.items():
            mine = self._params.get(key)
            if mine is None:
                continue
            if keep_default and mine.hasSpecifiedDefault():
                if not mine.dataTypeIs(Element):
                    continue
                default_ids = {e.getIdNumber() for e in mine.defaults}
                if mine.default.getIdNumber() >= 0 and default_ids != {e.getIdNumber() for e in param.values}:
                    continue
            mine.setValues(param.values)

    def specifyParamsDefault(self, other: ParamHandler | Mapping[str, Param]) -> None:
        """Makes ``other``'s values the defaults of the keys both maps have."""
        theirs = other._params if isinstance(other, ParamHandler) else other
        for key, param in theirs.items():
            if key in self._params:
                self._params[key].makeDefault(param.values)

    def printState(self) -> str:
        """Each param as ``key:[values] `` (an Element param with a value: ``key: <element> ``), in order; every
        entry ends with a space, as the original's (``'MyDict:[] '``; ``''`` when empty)."""
        text = ""
        for p in self._params.values():
            if p.isSpecified() and p.dataTypeIs(Element):
                text += f"{p.key}: {p.value.printState()} "
            else:
                text += p.printState() + " "
        return text

    def __repr__(self) -> str:
        return f"ParamHandler({list(self._params)})"
