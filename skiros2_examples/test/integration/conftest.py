"""Fixtures of the example tests: an example's launch file on a roscore of its own, its skills run with the
``skill`` CLI, and observers (``probe.py``) of its tf frames and skill progress on that roscore.

Each example runs on its own roscore (not the session's, nor a ROS_NAMESPACE on it): the examples use absolute
names (``/test_action_server``, ``/tf``, ``/tm/task_plan``) and their launch files leave parameters
(``/wm/init_scene``...) on the parameter server, which would meet the other tests' nodes.

The simulator's use cases (``sim_system``): the whole system of pick_place_sim.launch (or another launch file of
the simulator) on a roscore of its own, stepping as fast as it can, and tools that run on that master in child
processes (the demo runner, the recorder and the checker in ``sim_tools/``).
"""

import json
import os
import queue
import signal
import statistics
import subprocess
import sys
import threading
import time

import pytest

from skiros2_common.testing import RosMaster, stop_process

PROBE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "probe.py")
TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sim_tools")
MANAGER = "test_robot"


class Lines:
    """The lines a child process prints, read by a thread: ``next(timeout)`` (None at the end or on timeout)."""

    def __init__(self, stream):
        self._lines = queue.Queue()
        self.seen = []
        threading.Thread(target=self._read, args=(stream,), daemon=True).start()

    def _read(self, stream):
        for line in stream:
            self._lines.put(line.rstrip("\n"))
        self._lines.put(None)

    def next(self, timeout):
        try:
            line = self._lines.get(timeout=timeout)
        except queue.Empty:
            return None
        if line is not None:
            self.seen.append(line)
        return line

    def wait_for(self, predicate, timeout):
        """The first next line for which ``predicate(line)`` is true; fails the test at the end or on timeout."""
        deadline = time.monotonic() + timeout
        while True:
            line = self.next(max(0.0, deadline - time.monotonic()))
            if line is None:
                pytest.fail(f"no such line within {timeout} s; printed so far:\n" + "\n".join(self.seen[-30:]))
            if predicate(line):
                return line


class Probe:
    """``probe.py`` running on the example's master; ``records()`` stops it and returns what it recorded."""

    def __init__(self, args, env, log_path):
        self._log = open(log_path, "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen([sys.executable, PROBE, *args], env=env, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=self._log, text=True, start_new_session=True)
        self._lines = Lines(self.proc.stdout)

    def wait_ready(self, timeout=60.0):
        line = self._lines.next(timeout)
        assert line == "READY", f"probe not ready within {timeout} s: {line!r}\n{self.stderr()}"

    def records(self, timeout=30.0):
        self.proc.stdin.close()
        line = self._lines.next(timeout)
        assert line is not None, f"probe printed no records within {timeout} s:\n{self.stderr()}"
        assert self.proc.wait(timeout) == 0, self.stderr()
        return json.loads(line)

    def stderr(self):
        self._log.flush()
        with open(self._log.name) as f:
            return f.read()[-3000:]

    def stop(self):
        if self.proc.poll() is None:
            stop_process(self.proc)
        self._log.close()


class Example:
    """An example's roslaunch (``proc``) on its own master (``env``), with helpers to drive and observe it."""

    def __init__(self, proc, env, tmp_path):
        self.proc = proc
        self.env = env
        self._tmp = tmp_path
        self._probes = []
        self._children = []

    def output(self):
        return self.proc.output()

    def wait_for(self, predicate, timeout, what):
        """Polls ``predicate`` until it is true; fails the test on timeout or when roslaunch exited."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not self.proc.alive():
                pytest.fail(f"roslaunch exited while waiting for {what}:\n{self.output()[-4000:]}")
            if predicate():
                return
            time.sleep(0.1)
        pytest.fail(f"no {what} within {timeout} s:\n{self.output()[-4000:]}")

    def wait_log(self, text, timeout=30.0):
        self.wait_for(lambda: text in self.output(), timeout, repr(text))

    def cli(self, command, *args, timeout=120):
        """``rosrun skiros2_skill skill COMMAND ARGS --manager test_robot``, to its end."""
        return subprocess.run(["rosrun", "skiros2_skill", "skill", command, *args, "--manager", MANAGER],
                              capture_output=True, text=True, timeout=timeout, env=self.env)

    def skill(self, *args, timeout=120):
        """``skill run ARGS`` (see ``cli``)."""
        return self.cli("run", *args, timeout=timeout)

    def skill_started(self, *args):
        """The same, started: ``(Popen, Lines)`` of its output (stdout and stderr, unbuffered)."""
        proc = subprocess.Popen(["rosrun", "skiros2_skill", "skill", "run", *args, "--manager", MANAGER],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                env=dict(self.env, PYTHONUNBUFFERED="1"), start_new_session=True)
        self._children.append(proc)
        return proc, Lines(proc.stdout)

    def probe(self, *args):
        """``probe.py ARGS`` (see there), once it is connected."""
        probe = Probe(args, self.env, str(self._tmp / f"probe{len(self._probes)}.log"))
        self._probes.append(probe)
        probe.wait_ready()
        return probe

    def stop_cleanly(self):
        """Ctrl-C to roslaunch: exit code 0 and no error in the whole log."""
        code = self.proc.stop()
        log = self.output()
        assert code == 0, log[-3000:]
        for bad in ("Traceback", "[ERROR]", "[FATAL]"):
            assert bad not in log, log[-3000:]

    def close(self):
        for probe in self._probes:
            probe.stop()
        for child in self._children:
            stop_process(child)
        self.proc.stop()


def _assert_in_hand(distances):
    """The recorder's distances from an object to the tool show it held all along (not pushed, not dropped).

    They are tf samples of two publishers a few milliseconds apart while the robot moves about 5 m/s of wall
    time, so one sample may be off by a few cm on a loaded machine (3.9 cm seen once): the median is judged
    tightly, the worst sample loosely. A pushed object stays 4 cm or more from the tool (half the cube and a
    finger), a dropped one is left behind (more than 20 cm)."""
    assert distances and None not in distances, distances[:20]
    assert statistics.median(distances) < 0.015 and max(distances) < 0.08, sorted(distances)[-20:]


@pytest.fixture
def assert_in_hand():
    """``assert_in_hand(distances)``: see :func:`_assert_in_hand` (test modules cannot import conftest under
    --import-mode=importlib)."""
    return _assert_in_hand


@pytest.fixture
def launch_example(start_node, tmp_path):
    """``launch_example("x.launch", "arg:=value", ...)`` runs the launch file on a roscore of its own and returns
    an :class:`Example` once the skill manager is ready; everything is stopped at the end of the test."""
    started = []

    def _start(launch_file, *args):
        master = RosMaster(str(tmp_path / f"ros_home{len(started)}")).start()
        started.append(master)
        proc = start_node(["roslaunch", "--wait", "skiros2_examples", launch_file, *args],
                          name=launch_file.replace(".launch", ""), env=dict(master.env))
        example = Example(proc, dict(master.env), tmp_path)
        started.append(example)
        example.wait_log(f"/{MANAGER} ready", 120.0)
        return example

    yield _start
    for item in reversed(started):
        if isinstance(item, Example):
            item.close()
        else:
            item.stop()


# --- the simulator's use cases ---------------------------------------------------------------------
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
    from skiros2_common.testing import NodeProcess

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
