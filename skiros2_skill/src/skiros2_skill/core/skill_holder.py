"""SkillHolder: a skill (type, implementation, parameters, children) as clients and the task planner pass it.

.. code-block:: python

    from skiros2_skill.core.skill_holder import SkillHolder, deserialize_skill   # or skiros2_skill.ros.utils

    wait = SkillHolder("/test_robot", "skiros:Wait", "wait", {"Duration": Param("Duration", "", 2.0, 0)})
    text = wait.toJson()                    # {"manager", "type", "name", "ph": {key: param}, "children": [...]}
    again = deserialize_skill(text)         # nested trees included
    msg = wait.toMsg()                      # skiros2_msgs/ResourceDescription (params as JSON, reference §4.2)

The JSON form nests: ``children`` holds the JSON objects of the child SkillHolders. ``SkillHolder`` is registered
in the type registry of ``skiros2_common.core.type_registry`` (type name ``SkillHolder``), so a Param whose values
are SkillHolders serializes too.

This module imports no ROS package: the param codec (``skiros2_common.ros.utils``, which imports the message
package) is imported when a holder is first converted to JSON or to a message, so that core code (the task
planner's ``plan_to_task``) builds holders without ROS. ``skiros2_skill.ros.utils`` re-exports everything here
(the original's import path).
"""

from __future__ import annotations

import copy
import json

from skiros2_common.core.params import Param, ParamHandler
from skiros2_common.core.type_registry import DeserializationError, types

__all__ = ["DeserializationError", "SkillHolder", "copy_params", "deserialize_skill"]


def _codec():
    """The JSON and message codec of params (``skiros2_common.ros.utils``), imported on first use."""
    import skiros2_common.ros.utils as utils

    return utils


def copy_params(params):
    """A dict key -> Param that shares no value list with ``params`` (a dict or ParamHandler).

    (``copy.deepcopy`` of a Param shares its value list by design: reference §3.3.)
    """
    items = params.items() if hasattr(params, "items") else ((p.key, p) for p in params)
    out = {}
    for key, p in items:
        defaults = copy.deepcopy(p.getDefaultValues())
        q = Param(p.key, p.description, defaults if defaults else p.dataType(), p.paramType)
        values = copy.deepcopy(p.values)
        if values != defaults:
            q.setValues(values)
        out[key] = q
    return out


class SkillHolder:
    """A skill as seen from outside a skill manager.

    Args:
        manager: the name of the skill manager that runs it (e.g. ``/test_robot``), "" if any.
        type: the skill type (description), e.g. ``skiros:Wait``; ``Processor`` for a processor node of a plan.
        name: the implementation label (e.g. ``wait``), or the processor name for a ``Processor`` node.
        params_in: the parameters (a dict key -> Param, or a ParamHandler); copied (values included).
        children: child SkillHolders (plans are trees).
    """

    __slots__ = ["manager", "type", "name", "ph", "children"]

    def __init__(self, manager, type, name, params_in=None, children=None):  # noqa: A002 - the original's name
        self.manager = manager
        self.type = type
        self.name = name
        self.ph = ParamHandler(copy_params(params_in) if params_in is not None else None)
        self.children = list(children) if children is not None else []

    # --- the original's small API ---------------------------------------------------------------
    def addChild(self, child):
        """Appends a child SkillHolder; returns self."""
        self.children.append(child)
        return self

    def __call__(self, *children):
        for c in children:
            self.addChild(c)
        return self

    @property
    def params(self):
        """The parameters (the ParamHandler)."""
        return self.ph

    # --- conversions ----------------------------------------------------------------------------
    def toMsg(self):
        """The ``skiros2_msgs/ResourceDescription`` of this skill (children are not carried by the message)."""
        import skiros2_msgs.msg as msgs

        return msgs.ResourceDescription(type=self.type, name=self.name,
                                        params=_codec().serializeParamMap(self.ph.getParamMap()))

    def toDict(self):
        """The JSON-able dict ``{"manager", "type", "name", "ph": {key: param}, "children": [...]}``."""
        param2json = _codec().param2json
        return {
            "manager": self.manager,
            "type": self.type,
            "name": self.name,
            "ph": {k: param2json(p) for k, p in self.ph.items()},
            "children": [c.toDict() for c in self.children],
        }

    def toJson(self):
        """The JSON text of :meth:`toDict`."""
        return json.dumps(self.toDict())

    @classmethod
    def fromDict(cls, data):
        """Rebuilds a SkillHolder (and its children) from :meth:`toDict`'s form.

        Raises:
            DeserializationError: a field is missing or malformed.
        """
        if not isinstance(data, dict):
            raise DeserializationError(f"a skill must be a JSON object, got {str(data)[:200]}")
        for key in ("type", "name"):
            if key not in data:
                raise DeserializationError(f"the skill lacks the field '{key}': {str(data)[:200]}")
        json2param = _codec().json2param
        ph = data.get("ph", {})
        if isinstance(ph, list):
            params = [json2param(p) for p in ph]
        elif isinstance(ph, dict):
            params = [json2param(p) for p in ph.values()]
        else:
            raise DeserializationError(f"skill {data['type']}: 'ph' must be an object of params")
        children = data.get("children", [])
        if not isinstance(children, list):
            raise DeserializationError(f"skill {data['type']}: 'children' must be a list")
        holder = cls(data.get("manager", ""), data["type"], data["name"])
        holder.ph = ParamHandler({p.key: p for p in params})
        holder.children = [cls.fromDict(c) for c in children]
        return holder

    def copy(self):
        return copy.deepcopy(self)

    def __deepcopy__(self, memo):
        return SkillHolder(self.manager, self.type, self.name, self.ph.getParamMap(),
                           [copy.deepcopy(c, memo) for c in self.children])

    def __eq__(self, other):
        return isinstance(other, SkillHolder) and self.toDict() == other.toDict()

    def __repr__(self):
        params = ", ".join(p.printState() for p in self.ph.values())
        text = f"{self.manager}:{self.type}:{self.name}({params})" if self.manager else f"{self.type}:{self.name}({params})"
        if self.children:
            text += "[" + ", ".join(repr(c) for c in self.children) + "]"
        return text

    __str__ = __repr__


def deserialize_skill(data):
    """A SkillHolder tree from its JSON text (or its already decoded dict).

    Raises:
        DeserializationError: not valid JSON, or not the form of :meth:`SkillHolder.toJson`.
    """
    if isinstance(data, (str, bytes)):
        try:
            data = json.loads(data)
        except ValueError as e:
            raise DeserializationError(f"the skill is not valid JSON ({e}): {str(data)[:200]!r}") from None
    return SkillHolder.fromDict(data)


# the registration skiros2_common.ros.utils.registerClass makes, without importing the message package
types.bind("SkillHolder", SkillHolder)
types.add_encoder(SkillHolder, lambda _encoder, holder: holder.toDict())
types.add_decoder("SkillHolder", SkillHolder.fromDict)
