"""The stop guard: ``rosrun skiros2_examples stop_guard _robots:="[mobile_panda]"``.

A robot that is stopped (its task preempted, e.g. the GUI's Stop or ``skill stop``) or whose task failed while
its gripper holds an object must not be left holding it -- and must never drop it. The guard follows each robot's
skill manager (``~monitor``); when a task ends in failure and the world model says the robot's gripper contains
something, it starts the skill ``put_down_safely`` on that robot (back up, fold the arm, drive to a safe tray,
place it there). The skills themselves never open the gripper when preempted, so the object stays held until
then.

It does not react to the end of a ``put_down_safely`` task (stopping the recovery leaves the object held, in
the hand), nor to tasks that succeed.

Parameters:
  ~robots   the robots (skill manager names), default [mobile_panda]
"""

import queue
import sys
import threading

import rospy

import skiros2_common.tools.logger as log
from skiros2_common.core.world_element import Element

__all__ = ["StopGuard", "main"]

_TAG = "stop_guard"
RECOVERY = "put_down_safely"


class StopGuard:
    """Follows the robots' skill managers and puts held objects down after failed or stopped tasks."""

    def __init__(self, robots, timeout=60.0):
        from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        self.wmi = WorldModelInterface("stop_guard", make_cache=True, wait_timeout=timeout)
        self.managers = {}
        self._ended = queue.SimpleQueue()
        self._stop = threading.Event()
        for robot in robots:
            manager = SkillManagerInterface(robot, "stop_guard", timeout=timeout)
            manager.set_monitor_cb(lambda msg, r=robot: self._on_progress(r, msg))
            self.managers[robot] = manager
        self._worker = threading.Thread(target=self._work, name="stop_guard", daemon=True)
        self._worker.start()
        log.info(_TAG, f"guarding {', '.join(self.managers)}: a task that fails or is stopped while the robot "
                       f"holds something is followed by {RECOVERY}")

    def shutdown(self):
        self._stop.set()
        self._ended.put(None)
        self._worker.join(2.0)
        for manager in self.managers.values():
            manager.shutdown()

    def _on_progress(self, robot, msg):
        root = msg.progress[0] if msg.progress else None
        if root is None or root.parent_id != -1 or abs(root.progress_code) != 1 or root.state != 2:
            return
        top = [p.label for p in msg.progress if p.parent_id == root.id]
        self._ended.put((robot, root.task_id, top))

    def _work(self):
        while not self._stop.is_set():
            item = self._ended.get()
            if item is None:
                return
            robot, task_id, top = item
            try:
                self.react(robot, task_id, top)
            except Exception as exc:  # the world model or the manager went away: say so, go on
                log.error(_TAG, f"{robot}: after task {task_id}: {type(exc).__name__}: {exc}")

    def held_by(self, robot):
        """[(gripper, object)] the world model has in the robot's grippers."""
        element = self.wmi.resolve_element(Element("cora:Robot", f"skiros:{robot}"))
        if element is None:
            return []
        held = []
        stack = [r["dst"] for r in element.getRelations("-1", "skiros:hasA")]
        while stack:
            device = self.wmi.get_element(stack.pop())
            stack.extend(r["dst"] for r in device.getRelations("-1", "skiros:hasA"))
            if device.type == "rparts:GripperEffector":
                held.extend((device, self.wmi.get_element(r["dst"]))
                            for r in device.getRelations("-1", "skiros:contain"))
        return held

    def react(self, robot, task_id, top):
        if RECOVERY in top:
            log.warn(_TAG, f"{robot}: task {task_id} ({RECOVERY}) did not finish: the object stays in the hand")
            return
        held = self.held_by(robot)
        if not held:
            return
        manager = self.managers[robot]
        holder = manager.get_skill(RECOVERY)
        if holder is None:
            log.error(_TAG, f"{robot} has no skill {RECOVERY}: the object stays in the hand")
            return
        _, obj = held[0]
        tid = manager.execute(skill_list=[holder])
        log.info(_TAG, f"{robot}: task {task_id} ({', '.join(top)}) ended while holding {obj.label}: "
                       f"started {RECOVERY} (task {tid})")


def main(argv=None):
    """The node's entry point (``nodes/stop_guard``)."""
    from skiros2_common.ros.node_main import run_node
    from skiros2_common.tools.node_help import exit_if_help
    from skiros2_skill.ros.skill_manager_interface import SkillManagerError

    exit_if_help("rosrun skiros2_examples stop_guard [_robots:=\"[mobile_panda]\"]", __doc__, argv)

    def start(_stop):
        robots = rospy.get_param("~robots", ["mobile_panda"])
        return StopGuard(robots if isinstance(robots, list) else [robots])

    return run_node("stop_guard", start, argv=argv or sys.argv, expected=(SkillManagerError,), tag=_TAG)
