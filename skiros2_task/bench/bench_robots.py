#!/usr/bin/env python3
"""Benchmark: a two-robot goal's wall time against the same goal with one robot (real nodes).

Starts its own roscore, the world model, the skill managers /robot_a and /robot_b (skill library
``skiros2_task_test_lib`` of the tests: ``pick_part`` and ``place_part`` each take ``MOTION_TIME`` = 1 s) and the
task manager, then runs ``task_plan`` on /robot_a with the goal "each of 2K parts in its target":

- two robots: K parts in robot_a's cell (it stands at box_a and target_a), K in robot_b's cell: robot_a's steps run
  as task_plan's children, robot_b's on /robot_b, the two cells' steps at the same time;
- one robot: the same parts and containers, but robot_a stands at all four containers and robot_b at none, so all
  4K steps are robot_a's, one after the other.

The wall time is from the start command of task_plan to its end (planning included); the planning time is from
the start to the first "Executing" progress message. Run: ``python3 skiros2_task/bench/bench_robots.py``
(``--parts K`` per cell, default 2; ``--repeat R``, default 3; the median is shown).
"""

import argparse
import os
import statistics
import sys
import tempfile
import time

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [os.path.join(_HERE, "..", "test", "lib")]

import robot_cells  # noqa: E402


class System:
    def __init__(self):
        self.tmp = tempfile.mkdtemp(prefix="skiros2_bench_robots_")
        self.procs = []

    def start(self):
        from skiros2_common.testing import NodeProcess, RosMaster

        self.master = RosMaster(os.path.join(self.tmp, "ros_home")).start()
        os.environ.update({k: v for k, v in self.master.env.items() if k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
        env = robot_cells.env_with_lib(self.master.env)

        def start(name, cmd, services):
            proc = NodeProcess(cmd, env, os.path.join(self.tmp, f"{name}.log")).start()
            self.procs.append(proc)
            proc.wait_for_services(services, 60.0)

        os.makedirs(os.path.join(self.tmp, "wm"))
        start("wm", ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                     f"_workspace_dir:={os.path.join(self.tmp, 'wm')}", "_verbose:=false"], ["/wm/get"])
        import rospy

        rospy.init_node("bench_robots", disable_signals=True)
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        self.wmi = WorldModelInterface("bench_robots")
        self.a, self.b = robot_cells.add_robot(self.wmi, "robot_a"), robot_cells.add_robot(self.wmi, "robot_b")
        for name in ("robot_a", "robot_b"):
            start(name, robot_cells.manager_command(name), [f"/{name}/command"])
        start("tm", ["rosrun", "skiros2_task", "task_manager_node", "__name:=tm",
                     f"_workspace_dir:={os.path.join(self.tmp, 'pddl')}"], [])
        import actionlib

        import skiros2_msgs.msg as msgs

        client = actionlib.SimpleActionClient("/tm/task_plan", msgs.AssignTaskAction)
        if not client.wait_for_server(rospy.Duration(60)):
            raise RuntimeError("the task manager did not start")
        from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

        self.smi = SkillManagerInterface("/robot_a", "bench_robots")
        SkillManagerInterface("/robot_b", "bench_robots").shutdown()
        return self

    def stop(self):
        for proc in reversed(self.procs):
            proc.stop()
        if getattr(self, "master", None) is not None:
            self.master.stop()

    def scenario(self, tag, parts, two_robots):
        """Containers and parts; returns the goal."""
        w, a, b = self.wmi, self.a, self.b
        box_a = robot_cells.add_location(w, f"{tag}_box_a", a)
        target_a = robot_cells.add_location(w, f"{tag}_target_a", a)
        cell_b = (b,) if two_robots else (a,)
        box_b = robot_cells.add_location(w, f"{tag}_box_b", *cell_b)
        target_b = robot_cells.add_location(w, f"{tag}_target_b", *cell_b)
        moves = [(robot_cells.add_part(w, f"{tag}_a{i}", box_a), target_a) for i in range(parts)]
        moves += [(robot_cells.add_part(w, f"{tag}_b{i}", box_b), target_b) for i in range(parts)]
        return robot_cells.pick_and_place_goal(moves)

    def run(self, goal):
        """(wall time, planning time, steps) of task_plan with ``goal`` on /robot_a."""
        first_exec = []

        def on_progress(msg):
            for p in msg.progress:
                if p.label == "task_plan" and p.progress_message.startswith("Executing") and not first_exec:
                    first_exec.append((time.monotonic(), p.progress_message.count("\n")))

        skill = self.smi.get_skill("task_plan")
        skill.ph.specify("Goal", goal)
        self.smi.set_monitor_cb(on_progress)
        start = time.monotonic()
        tid = self.smi.execute(skill_list=[skill])
        end = self.smi.wait_for_task(tid, 300.0)
        wall = time.monotonic() - start
        self.smi.set_monitor_cb(None)
        if end is None or end.state != end.SUCCESS:
            raise RuntimeError(f"task_plan did not succeed: {end}")
        return wall, first_exec[0][0] - start, first_exec[0][1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--parts", type=int, default=2, help="parts per cell (default 2)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case; the median is shown (default 3)")
    args = parser.parse_args()
    system = System()
    try:
        system.start()
        print(f"{'case':>11} {'steps':>5} {'wall s':>7} {'planning s':>10} {'per step s':>10}")
        results = {}
        for case, two in (("one robot", False), ("two robots", True)):
            runs = [system.run(system.scenario(f"{'two' if two else 'one'}{i}", args.parts, two))
                    for i in range(args.repeat)]
            wall = statistics.median(r[0] for r in runs)
            planning = statistics.median(r[1] for r in runs)
            steps = runs[0][2]
            results[case] = wall
            print(f"{case:>11} {steps:>5} {wall:>7.2f} {planning:>10.2f} {wall / steps:>10.2f}", flush=True)
        print(f"two robots / one robot: {results['two robots'] / results['one robot']:.2f} of the wall time")
    finally:
        system.stop()


if __name__ == "__main__":
    main()
