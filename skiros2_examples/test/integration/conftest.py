"""Fixtures of the example tests: an example's launch file on a roscore of its own, its skills run with the
``skill`` CLI, and observers (``probe.py``) of its tf frames and skill progress on that roscore.

Each example runs on its own roscore (not the session's, nor a ROS_NAMESPACE on it): the examples use absolute
names (``/test_action_server``, ``/tf``, ``/tm/task_plan``) and their launch files leave parameters
(``/wm/init_scene``...) on the parameter server, which would meet the other tests' nodes.
"""

import json
import os
import queue
import subprocess
import sys
import threading
import time

import pytest

from skiros2_common.testing import RosMaster, stop_process

PROBE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "probe.py")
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
