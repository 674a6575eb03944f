"""Plan to task: a plan becomes a skill tree, as the original's AssignTask result carries it (reference §6.4).

Every step becomes the ``SkillHolder`` of the skill with that label (from the skill managers' skill lists),
its parameters filled positionally with the world-model elements of the step's arguments; the steps are the
children of ``SkillHolder("", "Processor", "Sequential")``. The result's JSON (``tree.toJson()``) is what the
original sends in the AssignTask result message (progress code 3).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from skiros2_common.core.world_element import Element
from skiros2_skill.core.skill_holder import SkillHolder
from skiros2_task.core.planner import GroundAction
from skiros2_task.core.problem import PlanningTask

__all__ = ["TaskError", "plan_to_task"]


class TaskError(Exception):
    """A plan step that cannot become a skill (no skill with that label, an argument not in the task)."""


def _manager_of(element):
    if element is not None and element.hasProperty("skiros:SkillMgr", not_none=True):
        return str(element.getProperty("skiros:SkillMgr").value).lstrip("/")
    return None


def _choose(label, candidates, elements):
    """One SkillHolder among the managers' holders of ``label``: the one whose manager is the robot of the step
    (its ``skiros:SkillMgr``) when the step has such a robot argument, else the last one (as the original)."""
    if isinstance(candidates, SkillHolder):
        return candidates
    candidates = list(candidates)
    if not candidates:
        raise TaskError(f"No skill manager has the skill '{label}'")
    wanted = {_manager_of(e) for e in elements} - {None}
    for holder in candidates:
        if str(holder.manager).lstrip("/") in wanted:
            return holder
    return candidates[-1]


def plan_to_task(plan: Iterable[GroundAction], task: PlanningTask,
                 skills: Mapping[str, SkillHolder | Iterable[SkillHolder]]) -> tuple[SkillHolder, str]:
    """The skill tree of a plan and its JSON.

    Args:
        plan: the plan steps (:meth:`PyperplanPlanner.plan`).
        task: the planning task the plan solves (its elements and action parameter keys).
        skills: skill label -> SkillHolder (or the SkillHolders of that label on several managers).

    Returns:
        (tree, json): ``SkillHolder("", "Processor", "Sequential", children=[...])`` and ``tree.toJson()``.

    Raises:
        TaskError: a step's skill is unknown, or an argument is not an element of the task.
    """
    children = []
    for step in plan:
        if step.action not in skills:
            raise TaskError(f"The plan uses the skill '{step.action}', which no skill manager offers")
        if step.action not in task.domain.actions:
            raise TaskError(f"The plan step {step} is not an action of the domain")
        keys = task.action_keys(step.action)
        if len(keys) != len(step.args):
            raise TaskError(f"The plan step {step} has {len(step.args)} arguments, the skill takes {len(keys)}")
        elements = []
        for arg in step.args:
            e = task.elements.get(arg)
            if e is None:
                raise TaskError(f"The plan step {step} uses '{arg}', which is not an element of the task")
            elements.append(e)
        holder = _choose(step.action, skills[step.action], elements).copy()
        for key, element in zip(keys, elements, strict=True):
            param = holder.ph[key] if holder.ph.hasParam(key) else None
            if param is None or not param.dataTypeIs(Element):
                raise TaskError(f"The skill '{step.action}' has no Element parameter '{key}'")
            param.setValues([element])
        children.append(holder)
    tree = SkillHolder("", "Processor", "Sequential", children=children)
    return tree, tree.toJson()
