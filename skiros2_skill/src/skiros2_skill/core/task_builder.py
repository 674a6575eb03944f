"""From the SkillHolders of a command to the tree of a task, refusing what cannot run.

Each holder becomes a SkillWrapper under a new Root (run in sequence); the children of a holder become the
node's children (a compound skill given children runs them instead of expanding its own). The values a holder carries become the
node's defaults, so that the blackboard does not override them; parameters not sent keep the description's
defaults. Refused, with a :class:`CommandError` that says why: an unknown skill, implementation or parameter, a
value of the wrong type, NaN or infinity in a value.
"""

from __future__ import annotations

import copy

from skiros2_common.core.params import Param, ParamHandler, ParamTypes
from skiros2_common.core.type_registry import types

from .param_checks import non_finite
from .skill import Root, SkillWrapper, normalise_skill_type

__all__ = ["CommandError", "TaskBuilder"]


class CommandError(Exception):
    """A command that cannot be carried out; the message says why."""


def _refuse_non_finite(param, skill):
    """CommandError when a value of ``param`` is or holds NaN or infinity."""
    values = param.values
    bad = non_finite(values[0] if len(values) == 1 else values)
    if bad:
        raise CommandError(f"parameter '{param.key}' of {skill} is {bad}: numbers must be finite (NaN and infinity "
                           "are refused)")


class TaskBuilder:
    """Builds task trees from SkillHolders for one manager.

    Args:
        wmi: the world model interface (given to the Root).
        instanciator: the manager's SkillInstanciator.
        skills: implementation label -> SkillHolder of the manager's skills (read when a tree is built).
        manager_name: the manager's name, for the messages.
    """

    def __init__(self, wmi, instanciator, skills, manager_name):
        self._wmi = wmi
        self._instanciator = instanciator
        self._skills = skills
        self._manager_name = manager_name

    def blackboard(self, robot):
        """A new task's blackboard: ``Robot`` is (a copy of) the manager's robot element."""
        robot = copy.deepcopy(robot)
        return ParamHandler({"Robot": Param("Robot", "The robot of this skill manager", robot, ParamTypes.Inferred)})

    def build(self, holders, blackboard):
        """The Root of a new task with a node per holder; parameters that only an implementation adds
        (``modifyDescription``) go to ``blackboard``.

        Raises:
            CommandError: no holders, an unknown skill or parameter, a value of the wrong type.
        """
        if not holders:
            raise CommandError("no skills to start")
        root = Root("root", self._wmi)
        for holder in holders:
            node, extra = self._make_node(holder)
            root.addChild(node)
            for key, param in extra.items():
                blackboard[key] = param
        return root

    def _make_node(self, holder):
        skills = self._skills
        instanciator = self._instanciator
        stype = holder.type
        name = holder.name or ""
        if not stype:
            known = skills.get(name)
            if known is None:
                raise CommandError(f"the skill '{name}' has no type and is not a skill of {self._manager_name} "
                                   f"({', '.join(skills) or 'none'})")
            stype = known.type
        stype = normalise_skill_type(stype)
        if name and not instanciator.has_plugin(name):
            raise CommandError(f"no implementation '{name}' is loaded (skills: {', '.join(skills) or 'none'})")
        try:
            node = SkillWrapper(stype, name, instanciator)
        except KeyError as exc:
            raise CommandError(exc.args[0] if exc.args else str(exc)) from None
        if name and instanciator.get_instance(name) is not None:
            if instanciator.get_instance(name).type != stype:
                raise CommandError(f"'{name}' implements {instanciator.get_instance(name).type}, not {stype}")
        extra = {}
        own = node.params
        impl = skills.get(name)
        for key, param in holder.ph.items():
            mine = own.get(key)
            if mine is None:
                if impl is not None and key in impl.ph:
                    _refuse_non_finite(param, f"{stype}:{name}")
                    extra[key] = param  # a param the implementation adds (modifyDescription): via the blackboard
                    continue
                raise CommandError(f"'{key}' is not a parameter of {stype}:{name} (parameters: {', '.join(own.keys())})")
            if param.values and not all(mine.dataTypeIs(v) for v in param.values):
                raise CommandError(f"parameter '{key}' of {stype}:{name} takes {types.name_of(mine.dataType())}, got "
                                   f"{types.name_of(param.dataType())} {param.values!r}")
            if not param.values and param.dataType() is not mine.dataType() and not mine.dataTypeIs(param.dataType()):
                raise CommandError(f"parameter '{key}' of {stype}:{name} takes {types.name_of(mine.dataType())}, got "
                                   f"{types.name_of(param.dataType())}")
            _refuse_non_finite(param, f"{stype}:{name}")
            mine.makeDefault(list(param.values))
        for child in holder.children:
            child_node, child_extra = self._make_node(child)
            node.addChild(child_node)
            extra.update(child_extra)
        return node, extra
