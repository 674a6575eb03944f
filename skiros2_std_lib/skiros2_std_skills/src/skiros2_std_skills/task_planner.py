"""Task planning as a skill: the ``TaskPlan`` description.

``TaskPlan`` (param ``Goal``: a PDDL goal such as ``(skiros:contain skiros:LargeBox-80 skiros:Starter-145)``)
is the description of the original's ``task_plan`` skill (reference §8): a compound skill that sends the goal
to the task manager (``TaskManagerInterface``), and once a plan arrives expands into one child per planned
skill under a SerialStar, then follows its children.

Only the description is here for now. The implementation ``task_plan`` belongs to the task-planning work
(package ``skiros2_task``, which provides the task manager and its interface) and is added to this module
with it. Until then a skill manager asked for ``task_plan`` reports that no such implementation is loaded;
nothing here pretends to plan.
"""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes

__all__ = ["TaskPlan"]


class TaskPlan(SkillDescription):
    """Plan and execute a sequence of skills that reaches ``Goal`` (a PDDL goal expression)."""

    def createDescription(self):
        self.addParam("Goal", str, ParamTypes.Required, description="PDDL goal, e.g. (skiros:contain a b)")
