"""Task planning as a skill: ``TaskPlan`` and its implementation ``task_plan`` (reference §8).

``task_plan`` sends its ``Goal`` (a PDDL goal such as ``(skiros:contain skiros:LargeBox-80 skiros:Product-3)``)
to the task manager (``/tm/task_plan``, :class:`skiros2_task.ros.task_manager_interface.TaskManagerInterface`)
and steps "Planning..." until the answer arrives:

- code 1 (planning failed): fails with the task manager's message, code -101;
- code 2 (nothing to do): succeeds with the message;
- code 3 (a plan): adds one child per planned step and follows them; it succeeds when they all do.

**Several robots.** A step of this skill manager's robot is a child running the planned skill here; a step the
plan gives to another robot is a ``task_plan_step`` child that starts the skill on that robot's skill manager
(its ``skiros:SkillMgr``), follows it over the manager's ROS interface (its progress is the child's progress
message) and preempts it when stopped (``skiros2_task.ros.remote_steps``). A plan of one robot runs as a
sequence (SerialStar); otherwise the children run under ``PlanOrder`` (``|plan|``): each step starts once the
earlier steps it depends on have succeeded (the previous step of its robot, the earlier steps of other robots
that share an element with it), so independent steps of different robots run at the same time.

**Re-planning.** When a step fails (its execution, or its preconditions at its start), ``task_plan`` asks the task
manager again -- it plans from the world model as it is now -- and goes on with the new plan, at most ``Replans``
times (default 3); then it fails with the last step's failure and says how many plans were tried. Each new plan
is shown in the progress messages. A stop does not re-plan: preempting ``task_plan`` stops its children (remote
steps included) and it fails with code -100; a remote step stopped on its own manager fails ``task_plan``
without re-planning (code -102).

The subtree is rebuilt at every start (``expand_on_start``). The skill managers need the planned skills loaded
(they are looked up by type and implementation label).
"""

from skiros2_common.core.abstract_skill import SkillDescription, State
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.primitive import PrimitiveBase
from skiros2_common.core.vocabulary import Progress, TaskResult
from skiros2_skill.core import processors
from skiros2_skill.core.skill import SerialStar, SkillBase

__all__ = ["TaskPlan", "TaskPlanStep", "task_plan", "task_plan_step"]

CODE_NO_TASK_MANAGER = Progress.SERVER_UNREACHABLE
CODE_PLANNING_FAILED = Progress.SERVER_UNREACHABLE  # the original's: the task manager gave no plan
CODE_PREEMPTED = Progress.TASK_PLAN_PREEMPTED
CODE_REMOTE_STOPPED = -102
DEFAULT_REPLANS = 3


class TaskPlan(SkillDescription):
    """Plan and execute a sequence of skills that reaches ``Goal`` (a PDDL goal expression)."""

    def createDescription(self):
        self.addParam("Goal", str, ParamTypes.Required, description="PDDL goal, e.g. (skiros:contain a b)")
        self.addParam("Replans", DEFAULT_REPLANS, ParamTypes.Optional,
                      description="how many times to plan again after a failed step")


class TaskPlanStep(SkillDescription):
    """A planned skill run on another robot's skill manager (a child that ``task_plan`` adds by itself)."""

    def createDescription(self):
        self.addParam("Manager", str, ParamTypes.Required, description="the skill manager, e.g. /robot_b")
        self.addParam("Skill", str, ParamTypes.Required, description="the planned skill (SkillHolder JSON)")
        self.addParam("Step", "", ParamTypes.Optional, description="the step as text, for the progress")


def _manager_of(robot):
    if robot is not None and robot.hasProperty("skiros:SkillMgr", not_none=True):
        return "/" + str(robot.getProperty("skiros:SkillMgr").value).lstrip("/")
    return None


def _element_ids(holder):
    """The elements a step works on: their ids, and ``abstract:<class>`` for an abstract one (two steps that
    ground an element of the same class may choose the same one)."""
    out = set()
    for p in holder.ph.getParamMap().values():
        for v in p.values:
            if hasattr(v, "getIdNumber"):
                out.add(v.id if v.id else f"abstract:{v.type}")
    return out


_PLAN_PROCESSORS = ("Sequential", "SerialStar", "Serial", "Selector", "SelectorStar", "ParallelFf", "ParallelFs")
"""The processors a plan's skill tree may name (an explicit list: a name from a message never picks any attribute)."""


def _processor(name):
    """A new processor of a plan's ``Processor`` node. Raises ValueError: a name not in :data:`_PLAN_PROCESSORS`."""
    if name not in _PLAN_PROCESSORS:
        raise ValueError(f"the plan names the processor {name!r}, which is none of {', '.join(_PLAN_PROCESSORS)}")
    return getattr(processors, name)()


def _step_text(holder):
    args = ", ".join(f"{k}={getattr(p.values[0], 'id', p.values[0]) or getattr(p.values[0], 'type', '')}"
                     for k, p in holder.ph.getParamMap().items() if p.values and k != "Robot")
    return f"{holder.name}({args})"


def _deepest_failure(node):
    """(label, message, code) of the deepest failed node with a negative code under ``node`` (itself included;
    a preempted node keeps its last, non-negative code)."""
    for child in node.children:
        if child.state == State.Failure:
            found = _deepest_failure(child)
            if found[2] < 0:
                return found
    return node.label, node.progress_msg, node.progress_code


class task_plan(SkillBase):
    """Plans ``Goal`` with the task manager, then executes the plan as its children; re-plans after a failure."""

    def createDescription(self):
        self.setDescription(TaskPlan(), self.__class__.__name__)
        self._expand_on_start = True
        self._tm = None
        self._node = None
        self._result = None
        self._executing = False
        self._plans = 0
        self._last_failure = None

    def expand(self, skill):
        """Keeps the node (the plan's steps become its children once planned)."""
        self._node = skill
        skill.setProcessor(SerialStar())

    # --- planning -------------------------------------------------------------------------------
    def _request_plan(self):
        self._result = None
        self._executing = False
        return self._tm.plan(self.params["Goal"].value, done_cb=self._on_done)

    def onStart(self):
        from skiros2_task.ros.task_manager_interface import TaskManagerInterface

        self._plans = 0
        self._last_failure = None
        replans = self.params["Replans"].value if self.params.hasParam("Replans") else DEFAULT_REPLANS
        self._replans = max(0, int(replans if replans is not None else DEFAULT_REPLANS))
        if self._tm is None:
            self._tm = TaskManagerInterface(author=self.label)
        if not self._request_plan():
            return self.startError("The task manager (/tm/task_plan) is not available: start it "
                                   "(roslaunch skiros2 task_mgr.launch, or skiros.launch task_mgr_on:=true)",
                                   CODE_NO_TASK_MANAGER)
        return True

    def _on_done(self, status, result):
        if result is None:
            self._result = (TaskResult.FAILED, f"The task manager gave no result (goal status {status})")
        else:
            self._result = (result.progress_code, result.progress_message)

    def execute(self):
        if self._executing:
            return self._after_steps()
        if self._result is None:
            return self.step("Planning..." if not self._plans else f"Planning again (plan {self._plans + 1})...")
        code, message = self._result
        if code == TaskResult.NOTHING_TO_DO:
            return self.success(message if not self._plans else f"Goal reached after {self._plans} plan(s) "
                                                                 f"({message})")
        if code != TaskResult.PLAN:
            if self._last_failure is not None:
                label, text, fcode = self._last_failure
                return self.fail(f"{label} failed: {text}; planning again failed too: {message} "
                                 f"({self._plans} plan(s) tried)", fcode or CODE_PLANNING_FAILED)
            return self.fail(message or "Planning failed.", CODE_PLANNING_FAILED)
        from skiros2_skill.ros.utils import DeserializationError, deserialize_skill

        try:
            task = deserialize_skill(message)
        except DeserializationError as exc:
            return self.fail(f"The task manager's plan cannot be read: {exc}", CODE_PLANNING_FAILED)
        lines = self._build(task.children)
        self._plans += 1
        self._executing = True
        head = "Executing the plan" if self._plans == 1 else f"Executing plan {self._plans} (re-planned)"
        return self.step(f"{head}:\n" + "\n".join(lines))

    def _build(self, children):
        """The plan's steps as children of the node: local skills, or task_plan_step for other robots."""
        from skiros2_task.core.schedule import PlanOrder, is_sequential, step_dependencies

        node = self._node
        node.clearChildren()
        mine = _manager_of(self.params["Robot"].value if self.params.hasParam("Robot") else None)
        steps, lines = [], []
        for holder in children:
            manager = "/" + str(holder.manager).lstrip("/") if holder.manager else mine
            text = _step_text(holder)
            if holder.type == "Processor":
                child = self.getNode(_processor(holder.name))
                self._add_nested(child, holder.children)
            elif manager is None or manager == mine:
                child = self.skill(holder.type, holder.name)
                child.specifyParamsDefault(holder.ph)
            else:
                child = self.skill("TaskPlanStep", "task_plan_step",
                                   specify={"Manager": manager, "Skill": holder.toJson(), "Step": text})
                text += f" on {manager}"
            node.addChild(child)
            steps.append((manager, _element_ids(holder)))
            lines.append(text)
        deps = step_dependencies(steps)
        node.setProcessor(SerialStar() if is_sequential(deps) else PlanOrder(deps))
        if not is_sequential(deps):
            lines = [f"{line}{'  after ' + ', '.join(str(j + 1) for j in d) if d else ''}"
                     for line, d in zip(lines, deps, strict=True)]
        return [f"{i}. {line}" for i, line in enumerate(lines, 1)]

    def _add_nested(self, node, children):
        for holder in children:
            if holder.type == "Processor":
                child = self.getNode(_processor(holder.name))
                self._add_nested(child, holder.children)
            else:
                child = self.skill(holder.type, holder.name)
                child.specifyParamsDefault(holder.ph)
            node.addChild(child)

    # --- after the steps ------------------------------------------------------------------------
    def _after_steps(self):
        if self._state == State.Success:
            return self.success("Goal reached" if self._plans == 1 else f"Goal reached after {self._plans} plans")
        failures = [_deepest_failure(c) for c in self._node.children if c.state == State.Failure]
        real = [f for f in failures if f[2] < 0 and f[2] != CODE_PREEMPTED]  # not a sibling stopped because of it
        label, text, code = (real or failures or [("a step", "failed", -1)])[0]
        if code == CODE_REMOTE_STOPPED:
            return self.fail(f"{label}: {text} (stopped on its manager: not re-planned)", CODE_REMOTE_STOPPED)
        if self._plans > self._replans:
            return self.fail(f"{label} failed: {text} ({self._plans} plans tried, Replans={self._replans})",
                             code or -1)
        self._last_failure = (label, text, code)
        self._node.clearChildren()  # the failed plan must not run again while the new one is planned
        if not self._request_plan():
            return self.fail(f"{label} failed: {text}; the task manager is not available to plan again",
                             code or -1)
        return self.step(f"{label} failed: {text}; planning again from the world model as it is now "
                         f"(plan {self._plans + 1} of at most {self._replans + 1})")

    def onPreempt(self):
        if not self._executing and self._tm is not None:
            self._tm.preempt()
            return self.fail("Planning preempted.", CODE_PREEMPTED)
        return self.fail("Preempted.", CODE_PREEMPTED)


class task_plan_step(PrimitiveBase):
    """Runs ``Skill`` on the skill manager ``Manager`` and follows it (see the module documentation)."""

    def createDescription(self):
        self.setDescription(TaskPlanStep(), self.__class__.__name__)
        self._remote = None

    def onStart(self):
        from skiros2_skill.ros.utils import DeserializationError, deserialize_skill
        from skiros2_task.ros.remote_steps import RemoteStep

        try:
            holder = deserialize_skill(self.params["Skill"].value)
        except DeserializationError as exc:
            return self.startError(f"The planned skill cannot be read: {exc}", CODE_PLANNING_FAILED)
        self._remote = RemoteStep(self.params["Manager"].value, holder, author="task_plan")
        self._remote.start()
        return True

    def execute(self):
        status = self._remote.poll()
        if status.state == "success":
            return self.success(status.message)
        if status.state == "failure":
            return self.fail(status.message, CODE_REMOTE_STOPPED if status.stopped else (status.code or -1))
        return self.step(status.message)

    def onPreempt(self):
        if self._remote is not None:
            self._remote.stop()
        return self.fail("Stopped (the remote task is preempted).", CODE_PREEMPTED)
