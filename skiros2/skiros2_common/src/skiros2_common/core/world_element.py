"""World elements: individuals of the world model with properties, relations and reasoner data.

An Element is a plain object; the world model interface adds it to, and reads it from, the world
model server. Relations are dicts ``{'src', 'type', 'dst', 'state', 'abstract'}`` where ``"-1"``
stands for the element itself.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, KeysView, ValuesView
from typing import Any

import skiros2_common.tools.logger as log
from skiros2_common.core.property import Property

_XSD_TYPES = {
    "xsd:double": float, "xsd:float": float, "xsd:decimal": float,
    "xsd:int": int, "xsd:integer": int, "xsd:long": int,
    "xsd:boolean": bool, "xsd:bool": bool,
    "xsd:string": str,
}

SELF = "-1"
"""Stands for the element itself at one end of a relation."""


def _new_property(key: str, value: Any) -> Property:
    """The property ``setProperty`` creates: typed from the value, or of the type given; None or an empty list
    make an empty str property."""
    if value is None or (isinstance(value, list) and not value):
        return Property(key, str)
    return Property(key, value)


def _convert(value: Any, datatype: type) -> Any:
    if isinstance(value, datatype):
        return value
    if datatype is bool and isinstance(value, str):
        from skiros2_common.core.property import parse_bool
        return parse_bool(value)
    return datatype(value)


class _ReasonerRegistry:
    """The reasoner plugins known in this process, loaded on first use.

    The packages to load come from a source function (the ROS layer sets one that reads the
    ``wm/reasoners_pkgs`` parameter); ``register`` adds instances directly (servers, tests).
    """

    packages_source: Callable[[], list[str]] | None
    by_name: dict[str, Any]
    by_data_code: dict[str, str]
    by_relation: dict[str, str]
    by_property: dict[str, str]

    def __init__(self) -> None:
        self.packages_source = None
        self.loaded = False
        self.by_name = {}
        self.by_data_code = {}
        self.by_relation = {}
        self.by_property = {}

    def register(self, reasoner: Any) -> None:
        name = reasoner.__class__.__name__
        self.by_name[name] = reasoner
        for code in reasoner.getAssociatedData():
            self.by_data_code[code] = name
        for rel in reasoner.getAssociatedRelations():
            self.by_relation[rel] = name
        for prop in reasoner.getAssociatedProperties():
            self.by_property[prop] = name

    def ensure_loaded(self) -> None:
        if self.loaded:
            return
        self.loaded = True
        packages = self.packages_source() if self.packages_source else []
        if not packages:
            return
        from skiros2_common.core.discrete_reasoner import DiscreteReasoner
        from skiros2_common.tools.plugin_loader import PluginLoader
        loader = PluginLoader()
        for package in packages:
            try:
                loader.load(package, DiscreteReasoner)
            except ImportError as e:
                log.error("Element", f"Cannot load reasoner package '{package}': {e}")
        for cls in loader:
            if cls.__name__ not in self.by_name:
                self.register(cls())

    def get(self, name: str) -> Any:
        self.ensure_loaded()
        if name not in self.by_name:
            raise KeyError(f"Reasoner '{name}' is not loaded (loaded: {sorted(self.by_name)}). "
                           "Check the wm/reasoners_pkgs parameter.")
        return self.by_name[name]


reasoners = _ReasonerRegistry()


def set_reasoner_packages_source(source: Callable[[], list[str]] | None) -> None:
    """Sets the function that lists the Python packages holding reasoner plugins."""
    reasoners.packages_source = source
    reasoners.loaded = False


class Element:
    """An individual of the world model.

    Args:
        etype: ontology class, e.g. ``"skiros:Product"``.
        elabel: free text or template name.
        eid: ``"<type>-<n>"`` once in the world model; ``""`` for an abstract element (a template).
    """

    _properties: dict[str, Property]
    _relations: list[dict]
    _local_relations: list[dict]

    def __init__(self, etype: str = "Unknown", elabel: str = "", eid: str = "") -> None:
        self._id = eid
        self._type = etype
        self._label = elabel
        self._properties = {}
        self._relations = []
        self._local_relations = []
        self._last_update = time.time()

    # --- identity -------------------------------------------------------------------------------
    @property
    def id(self) -> str:
        return self._id

    @id.setter
    def id(self, eid: str) -> None:
        self._id = eid

    @property
    def type(self) -> str:
        return self._type

    @type.setter
    def type(self, etype: str) -> None:
        self._type = etype
        self._touch()

    @property
    def label(self) -> str:
        return self._label

    @label.setter
    def label(self, label: str) -> None:
        self._label = label
        self._touch()

    def _touch(self) -> None:
        self._last_update = time.time()

    def getLastUpdate(self) -> float:
        """time.time() of the last change made through this object or one of its Property objects."""
        return max([self._last_update] + [p.last_update for p in self._properties.values()])

    def isAbstract(self) -> bool:
        """True if the element is not (yet) in the world model."""
        return self._id == ""

    def getIdNumber(self) -> int:
        """The integer between the first and the second ``-`` of the id (after its ``#``, if it has one):
        ``skiros:Starter-145`` -> 145; -1 when there is no ``-`` or no integer there."""
        tail = self._id[max(self._id.find("#"), 0):]
        parts = tail.split("-")
        if len(parts) < 2:
            return -1
        try:
            return int(parts[1])
        except ValueError:
            return -1

    def setUri(self, number: int) -> None:
        """Sets the id to ``<type>-<number>``."""
        self._id = f"{self._type}-{number}"
        self._touch()

    # --- properties -----------------------------------------------------------------------------
    @property
    def available_properties(self) -> KeysView[str]:
        return self._properties.keys()

    @property
    def properties(self) -> ValuesView[Property]:
        return self._properties.values()

    def hasProperty(self, key: str, value: Any = None, not_none: bool = False) -> bool:
        """True if the property exists (and holds ``value``; or, with not_none, any value)."""
        prop = self._properties.get(key)
        if prop is None:
            return False
        if value is not None:
            return prop.find(value) >= 0
        if not_none:
            return prop.isSpecified()
        return True

    def getProperty(self, key: str) -> Property:
        """The Property of ``key``.

        Raises:
            KeyError: the element has no such property.
        """
        try:
            return self._properties[key]
        except KeyError:
            raise KeyError(f"{self.printState()} has no property '{key}' (it has {sorted(self._properties)})") from None

    def setProperty(self, key: str, value: Any, datatype: str | None = None, force_convertion: bool = False) -> None:
        """Sets the values of a property, creating it if needed (reference §4.1a).

        Args:
            key: property name.
            value: a value, a list of values, a type (``setProperty("k", float)``: a property of that type without
                value, which a later ``setProperty("k", 0.5)`` fills), or None (no value).
            datatype: ``xsd:double|float|int|integer|boolean|string``: the property is replaced by one of that type
                and the values are converted to it (an unknown datatype is logged; the type then comes from the value).
            force_convertion: convert the values to the existing property's type.

        An existing property keeps its type: a value of another type is logged as an error and ignored.

        Raises:
            ValueError: a new property from a list mixing types.
        """
        reasoners_before = list(self._properties[key].values) \
            if key == "skiros:DiscreteReasoner" and key in self._properties else []
        if datatype:
            pytype = _XSD_TYPES.get(datatype)
            if pytype is None:
                log.warn("setProperty", f"{key}: datatype '{datatype}' not recognized (known: {sorted(_XSD_TYPES)}); "
                                        "the type is taken from the value")
                self._properties.pop(key, None)
            else:
                self._properties[key] = Property(key, pytype)
                force_convertion = True
        prop = self._properties.get(key)
        if prop is None:
            self._properties[key] = _new_property(key, value)
        else:
            self._set_existing(prop, value, force_convertion)
        self._touch()
        if key == "skiros:DiscreteReasoner":
            now = self._properties[key].values
            for name in reasoners_before:
                if name not in now:
                    self._detach_reasoner(name)
            for name in now:
                if name not in reasoners_before:
                    self._attach_reasoner(name)

    @staticmethod
    def _set_existing(prop: Property, value: Any, force_convertion: bool) -> None:
        if value is None:
            prop.setValues(None)
            return
        if force_convertion and not isinstance(value, type):
            values = value if isinstance(value, list) else [value]
            try:
                value = [_convert(v, prop.dataType()) for v in values]
            except (TypeError, ValueError) as e:
                log.error("setProperty", f"{prop.key}: cannot convert {values!r} to {prop.dataType().__name__}: {e}. "
                                         "Ignored.")
                return
        prop.setValues(value)

    def appendProperty(self, key: str, value: Any) -> None:
        """Adds a value to a property; an absent property is created as by ``setProperty(key, value)``."""
        if key in self._properties:
            self._properties[key].addValue(value)
            self._touch()
        else:
            self.setProperty(key, value)

    def removeProperty(self, key: str) -> None:
        """Removes a property (no error if absent); removing ``skiros:DiscreteReasoner`` detaches its reasoners."""
        prop = self._properties.pop(key, None)
        if prop is None:
            return
        self._touch()
        if key == "skiros:DiscreteReasoner":
            for name in prop.values:
                self._detach_reasoner(name)

    # --- relations ------------------------------------------------------------------------------
    @staticmethod
    def _end(x: str | Element) -> str | Element:
        """A relation end as stored: an id string, or an Element not yet in the world model."""
        if isinstance(x, Element) and x.id:
            return x.id
        return x

    def addRelation(self, subj: str | Element, pred: str, obj: str | Element, value: bool = True,
                    abstract: bool = False) -> None:
        """Adds a relation (no duplicates); ``"-1"`` stands for this element.

        An end that is an Element without id makes a local relation, written to the world model
        when this element is added through the world model interface; one with an id stands for its id.

        Raises:
            ValueError: an end that is neither an id (str) nor an Element.
        """
        for end in (subj, obj):
            if not isinstance(end, (str, Element)):
                raise ValueError(f"{self.printState()}: a relation end must be an id (str) or an Element, got "
                                 f"{type(end).__name__} {end!r}")
        subj, obj = self._end(subj), self._end(obj)
        rel = {"src": subj, "type": pred, "dst": obj, "state": value, "abstract": abstract}
        if isinstance(subj, Element) or isinstance(obj, Element):
            if rel not in self._local_relations:
                self._local_relations.append(rel)
        elif not self._find_relation(subj, pred, obj, value, abstract):
            self._relations.append(rel)
        self._touch()

    def _find_relation(self, subj: Any, pred: str, obj: Any, value: bool, abstract: bool) -> dict | None:
        for r in self._relations:
            if r["src"] == subj and r["type"] == pred and r["dst"] == obj \
                    and r.get("state", True) == value and r.get("abstract", False) == abstract:
                return r
        return None

    def setRelation(self, subj: str | Element, pred: str, obj: str | Element, value: bool = True,
                    abstract: bool = False) -> None:
        """Adds the relation after removing the others of ``pred`` that share its ``"-1"`` end(s).

        ``setRelation("-1", p, x)`` replaces every relation ``("-1", p, *)``; ``setRelation(x, p, "-1")`` every
        ``(*, p, "-1")``; with ``"-1"`` on neither side, every relation of ``p`` is removed first (the original's rule).
        """
        subj, obj = self._end(subj), self._end(obj)
        replaced = self.getRelations(subj if subj == SELF else "", pred, obj if obj == SELF else "")
        self._relations = [r for r in self._relations if not any(r is old for old in replaced)]
        self.addRelation(subj, pred, obj, value, abstract)

    def getRelations(self, subj: str = "", pred: str | list[str] | None = None, obj: str = "") -> list[dict]:
        """The relations matching the filters: ``""`` matches anything; ``pred`` is a predicate or a list of them
        (``[]``, ``""`` or a list whose first item is ``""``: any predicate)."""
        if isinstance(pred, str):
            pred = [pred]
        preds = None if not pred or pred[0] == "" else set(pred)
        return [r for r in self._relations
                if (subj == "" or r["src"] == subj) and (obj == "" or r["dst"] == obj)
                and (preds is None or r["type"] in preds)]

    def getRelation(self, subj: str = "", pred: str | list[str] | None = None, obj: str = "") -> dict | None:
        """The first matching relation, or None."""
        matches = self.getRelations(subj, pred, obj)
        return matches[0] if matches else None

    def hasRelation(self, subj: str, pred: str, obj: str, value: bool = True, abstract: bool = False) -> bool:
        """True if the relation is there. As the original, a subject ``"-1"`` or ``""`` (else such an object) is
        also tried as this element's id; and a relation stored with ``"-1"`` is found when asked with the id."""
        if self._find_relation(subj, pred, obj, value, abstract):
            return True
        if not subj or subj == SELF:
            if self._find_relation(self._id, pred, obj, value, abstract):
                return True
        elif (not obj or obj == SELF) and self._find_relation(subj, pred, self._id, value, abstract):
            return True
        if self._id and self._id in (subj, obj):
            s = SELF if subj == self._id else subj
            o = SELF if obj == self._id else obj
            return self._find_relation(s, pred, o, value, abstract) is not None
        return False

    def removeRelation(self, relation: dict) -> None:
        """Removes relations equal to ``relation`` (a dict; missing state/abstract keys match any)."""
        before = len(self._relations)
        self._relations = [r for r in self._relations if not all(r.get(k) == v for k, v in relation.items())]
        if len(self._relations) != before:
            self._touch()

    def removeRelations(self, relations: Iterable[dict]) -> None:
        for r in list(relations):
            self.removeRelation(r)

    def removeRelation2(self, subj: str, pred: str, obj: str, value: bool = True, abstract: bool = False) -> None:
        """Removes the relation with exactly these fields; logs an error when there is none."""
        relation = {"src": subj, "type": pred, "dst": obj, "state": value, "abstract": abstract}
        if self._find_relation(subj, pred, obj, value, abstract) is None:
            log.error("removeRelation2", f"{self.printState()} has no relation {relation}: nothing removed")
            return
        self.removeRelation(relation)

    # --- reasoner data --------------------------------------------------------------------------
    def _attach_reasoner(self, name: str) -> None:
        try:
            reasoner = reasoners.get(name)
        except KeyError as e:
            log.warn("Element", str(e))
            return
        reasoner.onAddProperties(self)

    def _detach_reasoner(self, name: str) -> None:
        try:
            reasoner = reasoners.get(name)
        except KeyError as e:
            log.warn("Element", str(e))
            return
        reasoner.onRemoveProperties(self)

    def _tag_reasoner(self, name: str) -> bool:
        """Adds ``name`` to ``skiros:DiscreteReasoner`` without attaching the reasoner; False if it was there."""
        prop = self._properties.get("skiros:DiscreteReasoner")
        if prop is None:
            self._properties["skiros:DiscreteReasoner"] = Property("skiros:DiscreteReasoner", name)
        elif prop.find(name) < 0:
            prop.addValue(name)
        else:
            return False
        self._touch()
        return True

    def setReasoner(self, name: str) -> None:
        """Tags the element with a reasoner, which adds its default properties."""
        if self._tag_reasoner(name):
            self._attach_reasoner(name)

    def unsetReasoner(self, name: str) -> None:
        """Removes a reasoner tag and the reasoner's properties."""
        if self.hasProperty("skiros:DiscreteReasoner", name):
            self.getProperty("skiros:DiscreteReasoner").removeValue(name)
            self._detach_reasoner(name)

    def getAssociatedReasonerId(self, key: str) -> str:
        """Name of the reasoner that owns a data code, relation or property, or ``""`` (the original's answer)."""
        reasoners.ensure_loaded()
        return reasoners.by_data_code.get(key) or reasoners.by_relation.get(key) or reasoners.by_property.get(key) \
            or ""

    def _reasoner_for(self, code: str) -> Any:
        name = self.getAssociatedReasonerId(code)
        if not name:
            raise KeyError(f"No loaded reasoner handles data '{code}' (loaded: {sorted(reasoners.by_name)})")
        return reasoners.get(name)

    def hasData(self, code: str) -> bool:
        return self._reasoner_for(code).hasData(self, code)

    def getData(self, code: str) -> Any:
        """Reasoner data, e.g. ``getData(":Position")`` -> [x, y, z]."""
        return self._reasoner_for(code).getData(self, code)

    def setData(self, code: str, data: Any) -> Any:
        """Sets reasoner data (attaching the reasoner if needed); returns what the reasoner's setData returns."""
        reasoner = self._reasoner_for(code)
        self.setReasoner(reasoner.__class__.__name__)
        result = reasoner.setData(self, data, code)
        self._touch()
        return result

    # --- matching -------------------------------------------------------------------------------
    def isInstance(self, abstract: Element, wmi: Any) -> bool:
        """True if this element matches the template ``abstract``.

        Type equal or a subclass, same label (unless the template's is empty or "Unknown"), every
        template property value present, and the template's relation placeholders true in the world model.
        """
        if self._type != abstract.type and self._type not in wmi.get_sub_classes(abstract.type):
            return False
        if abstract.label not in ("", "Unknown") and abstract.label != self._label:
            return False
        for prop in abstract.properties:
            if not self.hasProperty(prop.key):
                return False
            for v in prop.values:
                if v not in ("", None) and not self.hasProperty(prop.key, v):
                    return False
        for r in abstract.getRelations():
            if r.get("abstract"):
                continue
            if r["src"] == SELF and isinstance(r["dst"], str) and "-" in r["dst"][1:]:
                if bool(wmi.get_relations(self._id, r["type"], r["dst"])) != r.get("state", True):
                    return False
            elif r["dst"] == SELF and isinstance(r["src"], str) and "-" in r["src"][1:]:
                if bool(wmi.get_relations(r["src"], r["type"], self._id)) != r.get("state", True):
                    return False
        return True

    # --- printing -------------------------------------------------------------------------------
    def printState(self, verbose: bool = False, filter: str = "") -> str:
        """``"<id or type>-<label>"``; with verbose, a line per property (only the key ``filter`` if given) and a
        line per relation (its dict), as the original."""
        text = f"{self._id if self._id else self._type}-{self._label}"
        if not verbose:
            return text
        lines = [text]
        lines += [p.printState() for k, p in self._properties.items() if filter in ("", k)]
        lines += [str(r) for r in self._relations]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return self.printState()
