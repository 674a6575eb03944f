"""The demo runner of the simulator use cases: ``rosrun skiros2_examples pick_place_runner _goal:="(...)"``.

It waits for the system (world model, skill manager, task manager, simulator), asks the task manager for a plan
of the goal and prints it, runs the plan on the robot's skill manager while printing each skill's start and end,
then checks the result where it matters -- in the simulation (the object at rest inside its container, near the
centre) and in the world model (the container holds it, the poses agree) -- and ends with one line::

    RESULT: success: cube_red is in tray_b, 0.004 m from its centre; ...
    RESULT: failure: <why>

Its exit code is 0 on success, 1 on failure (2: the system did not come up).

Parameters:
  ~goal        the goal, in the task manager's syntax; element labels (cube_red, tray_b) may stand for ids
               (default: (skiros:contain tray_b cube_red))
  ~robot       the robot, i.e. its skill manager (default mobile_panda)
  ~robots, ~goals  several robots at the same time, one goal each (lists; instead of ~robot and ~goal)
  ~planner     task_manager (default: the task manager plans), or sequence (for one skiros:contain goal: drive
               to the object, pick it, drive to the container, place it; the robot's own arm): the task
               manager plans for the first robot that can, so robots working side by side get sequences
  ~mode        plan (use case A: run the plan), recover (use case B: the plan's place steps become
               place_or_recover: a failed place puts the object in a safe tray), stop (use case B: Stop the task
               ~stop_after seconds after the robot picked the object; the stop guard must then put it down in a
               safe tray)
  ~stop_after  seconds (default 1.0)
  ~timeout     seconds for the task (default 180)
  ~startup_timeout  seconds to wait for the system (default 120)
"""

import re
import sys
import threading
import time

import rospy

from skiros2_common.core.vocabulary import SCENE_ROOT, TaskResult
from skiros2_common.core.world_element import Element
from skiros2_world_model.core.world_model_abstract_interface import WmException

from .outcome import check_in_container

__all__ = ["Runner", "describe_step", "main"]

DEFAULT_GOAL = "(skiros:contain tray_b cube_red)"
_CONTAIN = re.compile(r"\(\s*skiros:contain\s+(\S+)\s+(\S+)\s*\)")


def describe_step(holder, name_of=str):
    """One step of a plan as text: the skill and its parameters that name world-model elements (by
    ``name_of(id)``), the robot left out."""
    args = []
    for key, param in holder.ph.items():
        value = param.value if param.values else None
        if key != "Robot" and isinstance(value, Element) and value.id:
            args.append(f"{key}={name_of(value.id)}")
    return f"{holder.name}({', '.join(args)})"


class SystemNotReady(RuntimeError):
    """A part of the system did not come up in time."""


_print_lock = threading.Lock()


def say(text):
    """Prints one line (whole, also when the monitor's thread prints at the same time)."""
    with _print_lock:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()


class Runner:
    """One run of a goal on one simulated robot (see the module documentation)."""

    def __init__(self, goal, robot, mode="plan", timeout=180.0, startup_timeout=120.0, stop_after=1.0,
                 planner="task_manager", prefix=""):
        if mode not in ("plan", "recover", "stop"):
            raise ValueError(f"unknown mode '{mode}' (plan, recover or stop)")
        if planner not in ("task_manager", "sequence"):
            raise ValueError(f"unknown planner '{planner}' (task_manager or sequence)")
        self.goal, self.robot_name, self.mode, self.planner, self.prefix = goal, robot, mode, planner, prefix
        self.timeout, self.startup_timeout, self.stop_after = timeout, startup_timeout, stop_after
        self.t0 = time.monotonic()
        self._seen = {}
        self.failures = []   # (skill label, message) of the skills that failed, in order

    def stamp(self):
        return f"[{time.monotonic() - self.t0:6.1f} s]{self.prefix}"

    # --- start-up ------------------------------------------------------------------------------------
    def _deadline_left(self, what):
        left = self.t0 + self.startup_timeout - time.monotonic()
        if left <= 0:
            raise SystemNotReady(f"{what} did not come up within {self.startup_timeout:.0f} s")
        return left

    def connect(self):
        """Waits for every part of the system; raises SystemNotReady naming the missing one."""
        import tf2_ros

        from skiros2_skill.ros.skill_manager_interface import SkillManagerError, SkillManagerInterface
        from skiros2_task.ros.task_manager_interface import TaskManagerInterface
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        self.tf = tf2_ros.Buffer()
        self._listener = tf2_ros.TransformListener(self.tf)
        say(f"{self.stamp()} waiting for the world model, the skill manager /{self.robot_name}, the task manager "
            "and the simulator")
        for service in ("/wm/get", "/sim/reset"):
            try:
                rospy.wait_for_service(service, self._deadline_left(service))
            except rospy.ROSException:
                raise SystemNotReady(f"{service} is not offered: is {'the world model' if 'wm' in service else 'the simulator'}"
                                     " running?") from None
        self.wmi = WorldModelInterface("pick_place_runner", make_cache=True)
        try:
            self.manager = SkillManagerInterface(self.robot_name, "pick_place_runner",
                                                 timeout=self._deadline_left("the skill manager"))
        except SkillManagerError as exc:
            raise SystemNotReady(str(exc)) from None
        self.tm = TaskManagerInterface(author="pick_place_runner", wait=self._deadline_left("the task manager"))
        if not self.tm.is_available():
            raise SystemNotReady("the task manager /tm/task_plan does not answer")
        self.manager.wait_for_monitor(5.0)
        robot = None
        while robot is None or not robot.hasProperty("skiros:PositionX", not_none=True):
            robot = self.wmi.resolve_element(Element("cora:Robot", f"skiros:{self.robot_name}"))
            if robot is None or not robot.hasProperty("skiros:PositionX", not_none=True):
                self._deadline_left(f"the robot skiros:{self.robot_name} (following its tf frames)")
                time.sleep(0.2)
        self.robot = robot
        say(f"{self.stamp()} ready: robot {robot.id} at {self._at(robot)}")

    def _at(self, robot):
        return ", ".join(self._label(r["dst"]) for r in robot.getRelations("-1", "skiros:at")) or "nowhere"

    def _label(self, eid):
        try:
            return f"{self.wmi.get_element(eid).label} ({eid})"
        except WmException:  # gone
            return eid

    # --- goal and plan -------------------------------------------------------------------------------
    def resolve_goal(self):
        """The goal with element labels replaced by ids (a token that is the label of one scene element)."""
        labels = {}
        for e in self.wmi.get_branch(SCENE_ROOT):
            labels.setdefault(e.label, []).append(e.id)

        def replace(match):
            token = match.group(0)
            ids = labels.get(token)
            return ids[0] if ids and len(ids) == 1 and ":" not in token else token

        return re.sub(r"[A-Za-z_][\w\-:]*", replace, self.goal)

    def plan(self, goal):
        """The planned SkillHolders, [] when the goal already holds. Raises RuntimeError without a plan."""
        from skiros2_skill.ros.utils import deserialize_skill

        say(f"{self.stamp()} planning {goal}")
        if not self.tm.plan(goal, wait=5.0):
            raise RuntimeError("the task manager /tm/task_plan does not answer")
        result = self.tm.wait_for_result(60.0)
        if result is None:
            raise RuntimeError("the task manager gave no answer within 60 s")
        if result.progress_code == TaskResult.NOTHING_TO_DO:
            return []
        if result.progress_code != TaskResult.PLAN:
            raise RuntimeError(f"no plan: {result.progress_message}")
        steps = deserialize_skill(result.progress_message).children
        say(f"{self.stamp()} the plan ({len(steps)} steps):")
        for i, holder in enumerate(steps, 1):
            say(f"    {i}. {self.describe(holder)}")
        return steps

    def sequence(self, goal):
        """Drive, pick, drive, place for the goal's one skiros:contain fact, with this robot's own arm."""
        facts = _CONTAIN.findall(goal)
        if len(facts) != 1:
            raise RuntimeError(f"the sequence planner takes one (skiros:contain <container> <object>) goal, not {goal}")
        container, obj = (self.wmi.get_element(e) for e in facts[0])
        sources = [r["src"] for r in obj.getRelations(pred="skiros:contain", obj="-1")]
        if not sources:
            raise RuntimeError(f"the world model has {obj.label} in nothing")
        source = self.wmi.get_element(sources[0])
        arms = [self.wmi.get_element(r["dst"]) for r in self.robot.getRelations("-1", "skiros:hasA")]
        arm = next((a for a in arms if a.type == "rparts:ArmDevice"), None)
        if arm is None:
            raise RuntimeError(f"{self.robot.id} has no arm")
        steps = []
        for name, values in (("drive", {"TargetLocation": source}), ("pick", {"Object": obj, "Arm": arm}),
                             ("drive", {"TargetLocation": container}),
                             ("place", {"PlacingLocation": container, "Arm": arm})):
            holder = self.manager.get_skill(name)
            if holder is None:
                raise RuntimeError(f"/{self.robot_name} has no skill {name}")
            for key, value in values.items():
                holder.ph[key].setValues([value])
            steps.append(holder)
        say(f"{self.stamp()} the sequence for {goal} ({len(steps)} steps):")
        for i, holder in enumerate(steps, 1):
            say(f"    {i}. {self.describe(holder)}")
        return steps

    def describe(self, holder):
        return describe_step(holder, self._label)

    def recovering(self, steps):
        """The plan with each ``place`` made a ``place_or_recover`` (use case B)."""
        out = []
        for holder in steps:
            if holder.name == "place":
                recover = self.manager.get_skill("place_or_recover")
                if recover is None:
                    raise RuntimeError(f"/{self.robot_name} has no skill place_or_recover")
                for key in ("PlacingLocation", "Arm"):
                    recover.ph[key].setValues(holder.ph[key].values)
                say(f"    (use case B: step {self.describe(holder)} runs as {self.describe(recover)})")
                holder = recover
            out.append(holder)
        return out

    # --- running -------------------------------------------------------------------------------------
    def on_progress(self, msg):
        parents = {p.id: p for p in msg.progress}
        for p in msg.progress:
            if p.type == ":Skill" or p.parent_id == -1:
                continue
            key = (p.task_id, p.id)
            state = {1: "succeeded", 2: "failed", 3: "running", 4: "idle"}.get(p.state, str(p.state))
            if self._seen.get(key) == state or state == "idle":
                continue
            self._seen[key] = state
            depth, parent = 0, parents.get(p.parent_id)
            while parent is not None and parent.parent_id != -1:
                depth += parent.type != ":Skill"
                parent = parents.get(parent.parent_id)
            text = f"{self.stamp()} {'    ' * depth}{p.label}: {state}"
            message = p.progress_message.splitlines()[0][:200] if p.progress_message else ""
            if state != "running" and message and message != "Start":
                text += f" ({message})"
            if state == "failed" and message and message not in ("End", "Preempted"):
                self.failures.append((p.label, message))
            say(text)

    def run(self, steps):
        """Runs the steps as one task; returns the root's final progress (None on timeout)."""
        self.manager.set_monitor_cb(self.on_progress)
        tid = self.manager.execute(skill_list=steps)
        if tid < 0:
            raise RuntimeError(f"/{self.robot_name} refused the task (its log says why)")
        if self.mode == "stop":
            self.stop_while_holding(tid)
        final = self.manager.wait_for_task(tid, self.timeout)
        if final is None:
            self.manager.preempt_one(tid)
            raise RuntimeError(f"the task did not end within {self.timeout:.0f} s (stopped)")
        return final

    def stop_while_holding(self, tid):
        """Stops the task ``stop_after`` s after the gripper holds something; then waits for the guard's task."""
        gripper = self._gripper()
        held_since = None
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.manager.wait_for_task(tid, 0.001) is not None:
                raise RuntimeError("the task ended before the robot held anything: nothing to stop")
            holding = self.wmi.get_element(gripper.id).getRelations("-1", "skiros:contain")
            if holding and held_since is None:
                held_since = time.monotonic()
            if held_since is not None and time.monotonic() - held_since >= self.stop_after:
                say(f"{self.stamp()} STOP: the robot holds {self._label(holding[0]['dst'])}; stopping task {tid}")
                self.manager.preempt_one(tid)
                self.manager.wait_for_task(tid, 10.0)
                self.wait_for_put_down(tid)
                return
            time.sleep(0.1)
        raise RuntimeError("the robot never held anything")

    def wait_for_put_down(self, stopped):
        say(f"{self.stamp()} waiting for the stop guard to put the object down")
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            others = [t for t in self.manager.tasks if t != stopped]
            if others:
                final = self.manager.wait_for_task(others[0], self.timeout)
                if final is None or final.state != 1:
                    raise RuntimeError(f"putting the object down failed: {final.progress_message if final else 'timeout'}")
                return
            time.sleep(0.1)
        raise RuntimeError("no task put the object down after the stop (is the stop guard running?)")

    def _gripper(self):
        for r in self.robot.getRelations("-1", "skiros:hasA"):
            arm = self.wmi.get_element(r["dst"])
            for g in arm.getRelations("-1", "skiros:hasA"):
                if self.wmi.get_element(g["dst"]).type == "rparts:GripperEffector":
                    return self.wmi.get_element(g["dst"])
        raise RuntimeError(f"{self.robot.id} has no gripper")

    # --- checking ------------------------------------------------------------------------------------
    def containers_for(self, container_id, obj_id):
        """The container the object should be in: the goal's, or (recover, stop) a safe tray that holds it."""
        if self.mode == "plan":
            return container_id
        obj = self.wmi.get_element(obj_id)
        for r in obj.getRelations(pred="skiros:contain", obj="-1"):
            holder = self.wmi.get_element(r["src"])
            if holder.type == "skiros:SafeTray" or (self.mode == "recover" and holder.id == container_id):
                return holder.id
        return container_id

    def check(self, goal):
        facts = _CONTAIN.findall(goal)
        if not facts:
            return True, "the goal has no skiros:contain fact to check in the simulation"
        results = [check_in_container(self.wmi, self.tf, obj, self.containers_for(container, obj))
                   for container, obj in facts]
        ok = all(r.ok for r in results)
        text = "; ".join(r.text if r.ok else f"{r.why} ({r.text})" if r.text else r.why for r in results)
        return ok, text

    def execute(self):
        """The whole run; returns (ok, text of the RESULT line)."""
        goal = self.resolve_goal()
        steps = self.plan(goal) if self.planner == "task_manager" else self.sequence(goal)
        if self.mode == "recover":
            steps = self.recovering(steps)
        if steps:
            started = time.monotonic()
            final = self.run(steps)
            say(f"{self.stamp()} task ended: {'success' if final.state == 1 else 'failure'} "
                f"({time.monotonic() - started:.1f} s)")
            if final.state != 1 and self.mode != "stop":
                _, text = self.check(goal)
                label, why = self.failures[0] if self.failures else ("the task", final.progress_message or "failed")
                return False, f"{label} failed: {why} -- {text}"
        else:
            say(f"{self.stamp()} the goal already holds: nothing to do")
        ok, text = self.check(goal)
        if ok and self.failures and self.mode == "recover":
            label, why = self.failures[0]
            text = f"recovered after {label} failed ({why}): {text}"
        return ok, text


def _run_all(runners):
    """Runs each runner's ``execute`` in a thread of its own; returns [(ok, text)]."""
    results = [None] * len(runners)

    def work(i, runner):
        try:
            results[i] = runner.execute()
        except (RuntimeError, ValueError) as exc:
            results[i] = (False, str(exc))

    threads = [threading.Thread(target=work, args=(i, r), daemon=True) for i, r in enumerate(runners)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return results


def main(argv=None):
    """The node's entry point (``nodes/pick_place_runner``); returns the exit code."""
    from skiros2_common.tools.node_help import exit_if_help

    exit_if_help("rosrun skiros2_examples pick_place_runner [_goal:=\"(...)\"] [_robot:=mobile_panda] "
                 "[_mode:=plan|recover|stop] [_planner:=task_manager|sequence] [_timeout:=180]", __doc__, argv)
    rospy.init_node("pick_place_runner", argv=argv or sys.argv, disable_signals=True)
    robots = rospy.get_param("~robots", [rospy.get_param("~robot", "mobile_panda")])
    goals = rospy.get_param("~goals", [rospy.get_param("~goal", DEFAULT_GOAL)])
    if len(robots) != len(goals):
        say(f"RESULT: failure: {len(robots)} robots but {len(goals)} goals: give one goal per robot")
        return 2
    options = dict(mode=rospy.get_param("~mode", "plan"), timeout=float(rospy.get_param("~timeout", 180.0)),
                   startup_timeout=float(rospy.get_param("~startup_timeout", 120.0)),
                   stop_after=float(rospy.get_param("~stop_after", 1.0)),
                   planner=rospy.get_param("~planner", "task_manager"))
    try:
        runners = [Runner(g, r, prefix=f" {r}:" if len(robots) > 1 else "", **options)
                   for r, g in zip(robots, goals, strict=True)]
        for runner in runners:
            runner.connect()
    except (SystemNotReady, ValueError) as exc:
        say(f"RESULT: failure: the system is not up: {exc}")
        rospy.signal_shutdown("not ready")
        return 2
    t0 = runners[0].t0
    try:
        results = _run_all(runners)
    except KeyboardInterrupt:
        results = [(False, "interrupted")] * len(runners)
        for runner in runners:
            runner.manager.preempt_all()
    ok = all(r[0] for r in results)
    if len(runners) == 1:
        text = results[0][1]
    else:
        text = "; ".join(f"{r.robot_name}: {'success' if res[0] else 'failure'}: {res[1]}"
                         for r, res in zip(runners, results, strict=True))
    say(f"RESULT: {'success' if ok else 'failure'}: {text} ({time.monotonic() - t0:.1f} s)")
    rospy.signal_shutdown("done")
    return 0 if ok else 1
