"""Fixtures of the simulator use-case tests: the whole system of pick_place_sim.launch (or another launch file) on
a roscore of its own, stepping as fast as it can, and tools that run on that master in child processes (the demo
runner, the recorder and the checker in ``sim_tools/``).

Each system runs on its own master: the std ``task_plan`` skill and the runner use absolute names (``/tm``,
``/sim``), and the launch leaves parameters behind.
"""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sim_tools")


class SimSystem:
    """A running launch file of the simulator examples and the tools to drive and watch it."""

    def __init__(self, master, proc, tmp_path):
        self.master, self.proc, self.tmp_path = master, proc, tmp_path
        self.env = dict(master.env)

    def wait_for(self, services, topics=(), timeout=120.0):
        import rosgraph

        graph = rosgraph.Master("/sim_tests", master_uri=self.master.uri)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not self.proc.alive():
                pytest.fail(f"the launch exited while starting:\n{self.proc.output()[-4000:]}")
            try:
                published = {t for t, _ in graph.getPublishedTopics("")}
                if all(graph.lookupService(s) for s in services) and all(t in published for t in topics):
                    return
            except (rosgraph.MasterError, OSError):
                pass
            time.sleep(0.3)
        pytest.fail(f"{services} {topics} not up within {timeout} s:\n{self.proc.output()[-4000:]}")

    def runner(self, timeout=300, **params):
        """Runs the demo runner with ``params`` (private parameters); returns the CompletedProcess."""
        cmd = ["rosrun", "skiros2_examples", "pick_place_runner"] + [f"_{k}:={v}" for k, v in params.items()]
        return subprocess.run(cmd, env=self.env, capture_output=True, text=True, timeout=timeout)

    def check(self, obj, container):
        """The independent checker's view of ``obj`` and ``container`` (see sim_tools/checker.py)."""
        run = subprocess.run([sys.executable, os.path.join(TOOLS, "checker.py"), obj, container], env=self.env,
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stdout + run.stderr
        return json.loads(run.stdout.strip().splitlines()[-1])

    def recorder(self, robot, *objects):
        """Starts the recorder (sim_tools/recorder.py); ``stop_recorder(proc)`` returns what it recorded."""
        out = str(self.tmp_path / f"record-{time.monotonic_ns()}.json")
        proc = subprocess.Popen([sys.executable, os.path.join(TOOLS, "recorder.py"), out, robot, *objects],
                                env=self.env, stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "recording", "the recorder did not start"
        proc.out = out
        return proc

    @staticmethod
    def stop_recorder(proc):
        proc.send_signal(signal.SIGINT)
        proc.wait(30)
        with open(proc.out) as f:
            return json.load(f)


@pytest.fixture
def sim_system(tmp_path):
    """``sim_system(launch_args..., launch="pick_place_sim.launch")`` starts the system (runner off, as fast as
    it can) and waits until the world model, the skill managers, the task manager and the simulator are up."""
    from skiros2_common.testing import NodeProcess, RosMaster

    started = []

    def start(*args, launch="pick_place_sim.launch", robots=("mobile_panda",)):
        master = RosMaster(str(tmp_path / "ros_home")).start()
        started.append(master)
        cmd = ["roslaunch", "--wait", "skiros2_examples", launch, "runner:=false", "real_time_factor:=0", *args]
        proc = NodeProcess(cmd, dict(master.env), str(tmp_path / "launch.log")).start()
        started.append(proc)
        system = SimSystem(master, proc, tmp_path)
        system.wait_for(["/wm/get", "/sim/reset"] + [f"/{r}/command" for r in robots], ["/tm/task_plan/status"])
        return system

    yield start
    for thing in reversed(started):
        thing.stop()
