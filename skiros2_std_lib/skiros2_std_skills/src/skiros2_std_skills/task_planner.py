"""Task planning as a skill: ``TaskPlan`` and its implementation ``task_plan`` (reference §8).

``task_plan`` sends its ``Goal`` (a PDDL goal such as ``(skiros:contain skiros:LargeBox-80 skiros:Product-3)``)
to the task manager (``/tm/task_plan``, :class:`skiros2_task.ros.task_manager_interface.TaskManagerInterface`)
and steps "Planning..." until the answer arrives:

- code 1 (planning failed): fails with the task manager's message, code -101;
- code 2 (nothing to do): succeeds with the message;
- code 3 (a plan): adds one child per planned skill (parameters as planned) under a SerialStar and then
  follows its children: it succeeds when they all do.

Preempted while planning, it cancels the planning and fails with code -100. The subtree is rebuilt at every
start (``expand_on_start``). The skill manager needs the planned skills loaded (they are looked up by type and
implementation label).
"""

from skiros2_common.core.abstract_skill import SkillDescription
from skiros2_common.core.params import ParamTypes
from skiros2_skill.core import processors
from skiros2_skill.core.skill import SerialStar, SkillBase

__all__ = ["TaskPlan", "task_plan"]

CODE_NO_TASK_MANAGER = -101
CODE_PLANNING_FAILED = -101
CODE_PREEMPTED = -100


class TaskPlan(SkillDescription):
    """Plan and execute a sequence of skills that reaches ``Goal`` (a PDDL goal expression)."""

    def createDescription(self):
        self.addParam("Goal", str, ParamTypes.Required, description="PDDL goal, e.g. (skiros:contain a b)")


class task_plan(SkillBase):
    """Plans ``Goal`` with the task manager, then executes the plan as its children (SerialStar)."""

    def createDescription(self):
        self.setDescription(TaskPlan(), self.__class__.__name__)
        self._expand_on_start = True
        self._tm = None
        self._node = None
        self._result = None
        self._planned = False

    def expand(self, skill):
        """Keeps the node (the plan's skills become its children once planned); its processor is SerialStar."""
        self._node = skill
        skill.setProcessor(SerialStar())

    def onStart(self):
        from skiros2_task.ros.task_manager_interface import TaskManagerInterface

        self._result = None
        self._planned = False
        if self._tm is None:
            self._tm = TaskManagerInterface(author=self.label)
        if not self._tm.plan(self.params["Goal"].value, done_cb=self._on_done):
            return self.startError("The task manager (/tm/task_plan) is not available: start it "
                                   "(roslaunch skiros2 task_mgr.launch, or skiros.launch task_mgr_on:=true)",
                                   CODE_NO_TASK_MANAGER)
        return True

    def _on_done(self, status, result):
        if result is None:
            self._result = (1, f"The task manager gave no result (goal status {status})")
        else:
            self._result = (result.progress_code, result.progress_message)

    def execute(self):
        if self._planned:
            return None  # follow the planned children
        if self._result is None:
            return self.step("Planning...")
        code, message = self._result
        if code == 2:
            return self.success(message)
        if code != 3:
            return self.fail(message or "Planning failed.", CODE_PLANNING_FAILED)
        from skiros2_skill.ros.utils import DeserializationError, deserialize_skill

        try:
            task = deserialize_skill(message)
        except DeserializationError as exc:
            return self.fail(f"The task manager's plan cannot be read: {exc}", CODE_PLANNING_FAILED)
        self._node.setProcessor(SerialStar())
        lines = []
        self._add_children(self._node, task.children, lines, 0)
        self._planned = True
        return self.step("Executing the plan:\n" + "\n".join(lines))

    def _add_children(self, node, children, lines, depth):
        for holder in children:
            if holder.type == "Processor":
                child = self.getNode(getattr(processors, holder.name)())
            else:
                child = self.skill(holder.type, holder.name)
                child.specifyParamsDefault(holder.ph)
            node.addChild(child)
            args = ", ".join(f"{k}={getattr(p.values[0], 'id', p.values[0])}"
                             for k, p in holder.ph.getParamMap().items() if p.values and k != "Robot")
            lines.append(f"{'  ' * depth}{holder.name}({args})")
            self._add_children(child, holder.children, lines, depth + 1)

    def onPreempt(self):
        if not self._planned and self._tm is not None:
            self._tm.preempt()
            return self.fail("Planning preempted.", CODE_PREEMPTED)
        return self.fail("Preempted.", CODE_PREEMPTED)
