"""Skill conditions: tests on parameter values and the world model (pre, hold and post conditions).

Every condition refers to skill parameters by key. ``evaluate(params, wmi)`` tests it,
``setDesiredState(params)`` writes it as a constraint into abstract Element params (used to
ground inferred parameters), ``setTrue``/``revert`` apply it for simulation, ``toElement`` exports
it to the world model. ``getDescription()`` reads ``[label] subject-predicate-object (desired)``.
"""

from __future__ import annotations

import operator as _op
from typing import Any

import skiros2_common.tools.logger as log
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import SELF, Element

_OPERATORS = {"=": _op.eq, "==": _op.eq, "!=": _op.ne, ">": _op.gt, "<": _op.lt, ">=": _op.ge, "<=": _op.le}


def _is_concrete(element: Element | None) -> bool:
    return element is not None and element.getIdNumber() >= 0


class ConditionBase:
    """Common state of conditions: a label, an ontology predicate/property and a desired state."""

    def __init__(self, clabel: str, olabel: str, desired_state: Any) -> None:
        self._label = clabel
        self._owl_label = olabel
        self._desired_state = desired_state
        self._description = ""

    @property
    def label(self) -> str:
        return self._label

    @property
    def owl_label(self) -> str:
        return self._owl_label

    @property
    def desired_state(self) -> Any:
        return self._desired_state

    @property
    def description(self) -> str:
        return self.getDescription()

    def _param_value(self, ph: ParamHandler, key: str) -> Any:
        param = ph[key]
        return param.value if param is not None else None

    def _describe(self, *ends: Any) -> str:
        return "[{}] {} ({})".format(self._label, "-".join(str(e) for e in ends), self._desired_state)

    def getDescription(self) -> str:
        """``[label] subject-predicate-object (desired state)``, with the last evaluated values."""
        return self._description or self._describe(*self._ends())

    def _ends(self) -> list[Any]:
        return [self._owl_label]

    def getKeys(self) -> list[str]:
        """The parameter keys the condition reads."""
        return []

    def remap(self, old: str, new: str) -> None:
        """Renames a parameter key."""

    def isEqual(self, other: ConditionBase) -> bool:
        """Same kind, same params and predicate, same desired state (the label does not count)."""
        return self._same_kind(other) and self._same_target(other) and self._desired_state == other._desired_state

    def hasConflict(self, other: ConditionBase) -> bool:
        """Same kind, same params and predicate, opposite desired state."""
        return self._same_kind(other) and self._same_target(other) and self._desired_state != other._desired_state

    def _same_kind(self, other: ConditionBase) -> bool:
        return type(self) is type(other)

    def _same_target(self, other: ConditionBase) -> bool:
        return self.getKeys() == other.getKeys() and self._owl_label == other._owl_label

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        raise NotImplementedError

    def setTrue(self, ph: ParamHandler, wmi: Any) -> Any:
        """Makes the condition true (simulation only)."""

    def revert(self, ph: ParamHandler, wmi: Any) -> Any:
        """Undoes ``setTrue``."""

    def setDesiredState(self, ph: ParamHandler) -> None:
        """Writes the condition as a constraint into the abstract Element params of ``ph``."""

    def _element(self, props: dict[str, Any]) -> Element:
        e = Element("skiros:" + self.__class__.__name__, self._label)
        for key, value in props.items():
            e.setProperty(key, value)
        return e

    def toElement(self) -> Element:
        """The condition as a world element (used to register skills)."""
        return self._element({"skiros:desiredState": self._desired_state})

    def __repr__(self) -> str:
        return self.getDescription()


class _OnSubject(ConditionBase):
    """A condition on one parameter (the subject)."""

    def __init__(self, clabel: str, olabel: str, subj: str, desired_state: Any) -> None:
        super().__init__(clabel, olabel, desired_state)
        self._subject_key = subj

    @property
    def subject_key(self) -> str:
        return self._subject_key

    def getKeys(self) -> list[str]:
        return [self._subject_key]

    def remap(self, old: str, new: str) -> None:
        if self._subject_key == old:
            self._subject_key = new

    def _ends(self) -> list[Any]:
        return [self._subject_key, self._owl_label]

    def toElement(self) -> Element:
        return self._element({"skiros:hasSubject": self._subject_key, "skiros:appliedOnType": self._owl_label,
                              "skiros:desiredState": self._desired_state})


class ConditionRelation(_OnSubject):
    """A relation ``subject predicate object`` between two Element params holds (or not)."""

    abstract = False

    def __init__(self, clabel: str, olabel: str, subj: str, obj: str, desired_state: Any) -> None:
        super().__init__(clabel, olabel, subj, desired_state)
        self._object_key = obj

    @property
    def object_key(self) -> str:
        return self._object_key

    def getKeys(self) -> list[str]:
        return [self._subject_key, self._object_key]

    def remap(self, old: str, new: str) -> None:
        super().remap(old, new)
        if self._object_key == old:
            self._object_key = new

    def _ends(self) -> list[Any]:
        return [self._subject_key, self._owl_label, self._object_key]

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        subj = self._param_value(ph, self._subject_key)
        obj = self._param_value(ph, self._object_key)
        if subj is None or obj is None:
            self._description = self._describe(self._subject_key, self._owl_label, self._object_key) + " missing param"
            return False
        self._description = self._describe(subj.id or subj.type, self._owl_label, obj.id or obj.type)
        if _is_concrete(subj) and _is_concrete(obj):
            return bool(wmi.get_relations(subj.id, self._owl_label, obj.id)) == self._desired_state
        return self._exists_in_model(subj, obj, wmi) == self._desired_state

    def _exists_in_model(self, subj: Element, obj: Element, wmi: Any) -> bool:
        """For abstract ends: does any individual of the ends' types satisfy the relation (or one of its
        sub-properties, as for concrete ends)?"""
        where = []
        s = subj.id if _is_concrete(subj) else "?s"
        o = obj.id if _is_concrete(obj) else "?o"
        if not _is_concrete(subj):
            where.append(f"?s rdf:type/rdfs:subClassOf* {subj.type} .")
        if not _is_concrete(obj):
            where.append(f"?o rdf:type/rdfs:subClassOf* {obj.type} .")
        predicates = " ".join(wmi.get_sub_properties(self._owl_label)) or self._owl_label
        query = "SELECT * WHERE {{ VALUES ?rel {{ {} }} {} ?rel {} . {} }} LIMIT 1".format(
            predicates, s, o, " ".join(where))
        return bool(wmi.query_ontology(query))

    def setDesiredState(self, ph: ParamHandler) -> None:
        subj = self._param_value(ph, self._subject_key)
        obj = self._param_value(ph, self._object_key)
        if subj is not None and subj.getIdNumber() < 0:
            subj.addRelation(SELF, self._owl_label, self._object_key, self._desired_state, self.abstract)
        elif obj is not None and obj.getIdNumber() < 0:
            obj.addRelation(self._subject_key, self._owl_label, SELF, self._desired_state, self.abstract)

    def setTrue(self, ph: ParamHandler, wmi: Any) -> Any:
        self._set_relation(ph, wmi, self._desired_state)

    def revert(self, ph: ParamHandler, wmi: Any) -> Any:
        self._set_relation(ph, wmi, not self._desired_state)

    def _set_relation(self, ph: ParamHandler, wmi: Any, value: bool) -> Any:
        subj = self._param_value(ph, self._subject_key)
        obj = self._param_value(ph, self._object_key)
        if _is_concrete(subj) and _is_concrete(obj):
            wmi.set_relation(subj.id, self._owl_label, obj.id, value)

    def toElement(self) -> Element:
        return self._element({"skiros:hasSubject": self._subject_key, "skiros:hasObject": self._object_key,
                              "skiros:appliedOnType": self._owl_label, "skiros:desiredState": self._desired_state})


class AbstractConditionRelation(ConditionRelation):
    """The ontology allows the relation between the params' types (a class restriction exists)."""

    abstract = True

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        subj = self._param_value(ph, self._subject_key)
        obj = self._param_value(ph, self._object_key)
        if subj is None or obj is None:
            self._description = self._describe(self._subject_key, self._owl_label, self._object_key) + " missing param"
            return False
        self._description = self._describe(subj.type, self._owl_label, obj.type)
        query = (f"SELECT ?xt WHERE {{ ?xt rdfs:subClassOf [ owl:onProperty {self._owl_label} ; ?q ?yt ] . "
                 f"{{ {subj.type} rdfs:subClassOf* ?xt }} UNION {{ ?xt rdfs:subClassOf* {subj.type} }} "
                 f"{{ {obj.type} rdfs:subClassOf* ?yt }} UNION {{ ?yt rdfs:subClassOf* {obj.type} }} }} LIMIT 1")
        return bool(wmi.query_ontology(query)) == self._desired_state

    def setDesiredState(self, ph: ParamHandler) -> None:
        subj = self._param_value(ph, self._subject_key)
        obj = self._param_value(ph, self._object_key)
        if subj is not None and subj.getIdNumber() < 0:
            subj.addRelation(SELF, self._owl_label, self._object_key, self._desired_state, True)
        if obj is not None and obj.getIdNumber() < 0:
            obj.addRelation(self._subject_key, self._owl_label, SELF, self._desired_state, True)


class ConditionProperty(_OnSubject):
    """A property of an Element param compares to a value: ``=`` (the value is among the
    property's values), ``!=``, ``>``, ``<``, ``>=``, ``<=`` (on the first value)."""

    def __init__(self, clabel: str, olabel: str, subj: str, operator: str, value: Any, desired_state: Any) -> None:
        super().__init__(clabel, olabel, subj, desired_state)
        if operator not in _OPERATORS:
            raise ValueError(f"Condition {clabel}: unknown operator '{operator}' (use one of {list(_OPERATORS)})")
        self._operator = operator
        self._value = value

    @property
    def operator(self) -> str:
        return self._operator

    @property
    def value(self) -> Any:
        return self._value

    def _same_target(self, other: Any) -> bool:  # other: a condition of the same class
        return super()._same_target(other) and self._operator == other._operator and self._value == other._value

    def _ends(self) -> list[Any]:
        return [self._subject_key, self._owl_label, f"{self._operator}{self._value}"]

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        subj = self._param_value(ph, self._subject_key)
        if subj is None:
            self._description = self._describe(*self._ends()) + " missing param"
            return False
        self._description = self._describe(subj.id or subj.type, self._owl_label, f"{self._operator}{self._value}")
        if self._operator in ("=", "=="):
            return subj.hasProperty(self._owl_label, self._value) == self._desired_state
        if not subj.hasProperty(self._owl_label, not_none=True):
            return False
        try:
            result = _OPERATORS[self._operator](subj.getProperty(self._owl_label).value, self._value)
        except TypeError as e:
            log.error(self._label, f"cannot compare {self._owl_label}: {e}")
            return False
        return result == self._desired_state

    def setDesiredState(self, ph: ParamHandler) -> None:
        subj = self._param_value(ph, self._subject_key)
        if subj is None or subj.getIdNumber() >= 0 or self._operator not in ("=", "=="):
            return
        if self._desired_state:
            subj.appendProperty(self._owl_label, self._value)
        elif subj.hasProperty(self._owl_label, self._value):
            subj.getProperty(self._owl_label).removeValue(self._value)

    def setTrue(self, ph: ParamHandler, wmi: Any) -> Any:
        subj = self._param_value(ph, self._subject_key)
        if subj is None:
            return
        if self._desired_state:
            subj.setProperty(self._owl_label, self._value)
        elif subj.hasProperty(self._owl_label, self._value):
            subj.getProperty(self._owl_label).removeValue(self._value)
        if _is_concrete(subj):
            wmi.update_element_properties(subj)

    def toElement(self) -> Element:
        return self._element({"skiros:hasSubject": self._subject_key, "skiros:appliedOnType": self._owl_label,
                              "skiros:operator": self._operator, "skiros:desiredValue": self._value,
                              "skiros:desiredState": self._desired_state})


class ConditionHasProperty(_OnSubject):
    """An Element param has a property with a value (or not)."""

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        param = ph[self._subject_key]
        subj = param.value if param is not None else None
        if subj is None:
            self._description = self._describe(*self._ends()) + " missing param"
            return False
        self._description = self._describe(subj.id or subj.type, self._owl_label)
        if subj.getIdNumber() < 0:
            return param.paramType == ParamTypes.Optional
        return subj.hasProperty(self._owl_label, not_none=True) == self._desired_state

    def setDesiredState(self, ph: ParamHandler) -> None:
        subj = self._param_value(ph, self._subject_key)
        if subj is None or subj.getIdNumber() >= 0:
            return
        if self._desired_state:
            if not subj.hasProperty(self._owl_label):
                subj.setProperty(self._owl_label, "")
        else:
            subj.removeProperty(self._owl_label)


class ConditionIsSpecified(_OnSubject):
    """A param holds an element that is in the world model (or not)."""

    def __init__(self, clabel: str, subj: str, desired_state: Any) -> None:
        super().__init__(clabel, "", subj, desired_state)

    def _ends(self) -> list[Any]:
        return [self._subject_key, "specified"]

    def _same_kind(self, other: ConditionBase) -> bool:
        # ConditionGenerate tests the same thing: "HasX" (Generate, True) conflicts with "UnsetX" (IsSpecified, False)
        return isinstance(other, ConditionIsSpecified)

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        subj = self._param_value(ph, self._subject_key)
        specified = isinstance(subj, Element) and subj.getIdNumber() >= 0 or \
            (subj is not None and not isinstance(subj, Element))
        self._description = self._describe(self._subject_key, "specified")
        return specified == self._desired_state

    def toElement(self) -> Element:
        return self._element({"skiros:hasSubject": self._subject_key, "skiros:desiredState": self._desired_state})


class ConditionGenerate(ConditionIsSpecified):
    """Like ConditionIsSpecified; as a post condition, the skill generates (or consumes) the element."""

    def setTrue(self, ph: ParamHandler, wmi: Any) -> Any:
        param = ph[self._subject_key]
        if param is None or not param.dataTypeIs(Element):
            return
        if self._desired_state and param.value is not None and param.value.getIdNumber() < 0:
            param.setValue(wmi.add_element(param.value))
        elif not self._desired_state and _is_concrete(param.value):
            wmi.remove_element(param.value)


class ConditionOnType(_OnSubject):
    """The type of an Element param is ``value`` or a subclass of it."""

    def __init__(self, clabel: str, subj: str, value: str) -> None:
        super().__init__(clabel, "rdf:type", subj, True)
        self._value = value

    @property
    def value(self) -> str:
        return self._value

    def _same_target(self, other: Any) -> bool:  # other: a condition of the same class
        return super()._same_target(other) and self._value == other._value

    def _ends(self) -> list[Any]:
        return [self._subject_key, "type", self._value]

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        subj = self._param_value(ph, self._subject_key)
        if subj is None:
            self._description = self._describe(*self._ends()) + " missing param"
            return False
        self._description = self._describe(subj.id or subj.type, "type", self._value)
        return subj.type == self._value or subj.type in wmi.get_sub_classes(self._value)

    def setDesiredState(self, ph: ParamHandler) -> None:
        subj = self._param_value(ph, self._subject_key)
        if subj is not None and subj.getIdNumber() < 0:
            subj.type = self._value

    def toElement(self) -> Element:
        return self._element({"skiros:hasSubject": self._subject_key, "skiros:desiredValue": self._value})


class ConditionOr(ConditionBase):
    """True when any of its child conditions is (with desired state False: when none is)."""

    _children: list[ConditionBase]

    def __init__(self, desired_state: Any = True) -> None:
        super().__init__("Or", "", desired_state)
        self._children = []

    @property
    def children(self) -> list[ConditionBase]:
        return self._children

    def addCondition(self, condition: ConditionBase) -> ConditionOr:
        self._children.append(condition)
        return self

    def getKeys(self) -> list[str]:
        keys = []
        for c in self._children:
            keys += [k for k in c.getKeys() if k not in keys]
        return keys

    def remap(self, old: str, new: str) -> None:
        for c in self._children:
            c.remap(old, new)

    def _same_target(self, other: Any) -> bool:  # other: a ConditionOr
        return len(self._children) == len(other._children) and all(
            a.isEqual(b) for a, b in zip(self._children, other._children, strict=True))

    def getDescription(self) -> str:
        return "[Or] ({}) ({})".format(" OR ".join(c.getDescription() for c in self._children), self._desired_state)

    def evaluate(self, ph: ParamHandler, wmi: Any) -> bool:
        return any(c.evaluate(ph, wmi) for c in self._children) == self._desired_state

    def setDesiredState(self, ph: ParamHandler) -> None:
        for c in self._children:
            c.setDesiredState(ph)

    def setTrue(self, ph: ParamHandler, wmi: Any) -> Any:
        if self._children:
            self._children[0].setTrue(ph, wmi)

    def revert(self, ph: ParamHandler, wmi: Any) -> Any:
        if self._children:
            self._children[0].revert(ph, wmi)

    def toElement(self) -> Element:
        e = super().toElement()
        for c in self._children:
            e.addRelation(SELF, "skiros:hasCondition", c.toElement())
        return e
