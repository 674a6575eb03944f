"""Helpers for integration tests: a real roscore on a free port and ROS nodes run as child processes.

Used by the workspace's pytest fixtures (``conftest.py`` at the repository root); usable from any
test suite of a skill library. Everything started here is stopped by PID.
"""

import os
import signal
import socket
import subprocess
import time
import xmlrpc.client


def free_port():
    """A TCP port on 127.0.0.1 that is free now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def master_pid(uri, timeout=0.5):
    """The pid of the ROS master answering at ``uri``, or None when none answers."""
    proxy = xmlrpc.client.ServerProxy(uri)
    socket.setdefaulttimeout(timeout)
    try:
        code, _, pid = proxy.getPid("/skiros2_testing")
        return pid if code == 1 else None
    except (OSError, xmlrpc.client.Error):
        return None
    finally:
        socket.setdefaulttimeout(None)


def parent_pid(pid):
    """The parent's pid of process ``pid`` (Linux /proc), or None when there is no such process."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def master_is_up(uri, timeout=0.5):
    """True if a ROS master answers at ``uri``."""
    return master_pid(uri, timeout) is not None


def stop_process(proc, timeout=10.0):
    """SIGINT, then SIGTERM, then SIGKILL the process group of ``proc``; returns its exit code."""
    if proc.poll() is not None:
        return proc.returncode
    for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            return proc.wait(wait)
        except subprocess.TimeoutExpired:
            continue
    return proc.poll()


class RosMaster:
    """A roscore on a free port of 127.0.0.1, with its own ROS_HOME.

    Args:
        ros_home: folder for logs (a fresh temporary one by default).
    """

    def __init__(self, ros_home):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.ros_home = ros_home
        self.proc = None

    @property
    def env(self):
        """The environment for processes that use this master."""
        env = dict(os.environ)
        env.update(ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1", ROS_HOME=self.ros_home, PYTHONUNBUFFERED="1")
        env.pop("ROS_HOSTNAME", None)
        return env

    def env_with_path(self, *dirs):
        """:attr:`env` with ``dirs`` first on PYTHONPATH (a test's skill library, for the nodes it starts)."""
        env = self.env
        env["PYTHONPATH"] = os.pathsep.join([*dirs, env.get("PYTHONPATH", "")])
        return env

    def start(self, timeout=20.0, attempts=3):
        """Starts roscore and waits until it answers; a port taken meanwhile (parallel test runs) means a new one."""
        os.makedirs(self.ros_home, exist_ok=True)
        for attempt in range(1, attempts + 1):
            if self._start_once(timeout):
                return self
            if attempt < attempts:
                self.port = free_port()
                self.uri = f"http://127.0.0.1:{self.port}"
        raise RuntimeError(f"roscore did not start on a free port in {attempts} attempts; see "
                           f"{os.path.join(self.ros_home, 'roscore.out')}")

    def _start_once(self, timeout):
        """True when our roscore answers; False when its port turned out to be taken (it is stopped then)."""
        self.log = open(os.path.join(self.ros_home, "roscore.out"), "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(["roscore", "-p", str(self.port)], env=self.env, stdout=self.log,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                self.stop()
                return False
            pid = master_pid(self.uri)
            if pid is not None:
                if parent_pid(pid) == self.proc.pid:          # rosmaster is a child of our roscore
                    self._wait_for_rosout(deadline)           # roslaunch done: it now stops at once on SIGINT
                    return True
                try:                                          # another run's master holds the port: roscore
                    self.proc.wait(5.0)                       # says so and exits by itself
                except subprocess.TimeoutExpired:
                    pass
                self.stop()
                return False
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"roscore did not answer on {self.uri} within {timeout} s")

    def _wait_for_rosout(self, deadline):
        proxy = xmlrpc.client.ServerProxy(self.uri)
        while time.monotonic() < deadline:
            try:
                code, _, _ = proxy.lookupNode("/skiros2_testing", "/rosout")
                if code == 1:
                    return
            except (OSError, xmlrpc.client.Error):
                pass
            time.sleep(0.05)

    def stop(self):
        if self.proc is not None:
            stop_process(self.proc)
            self.proc = None
            self.log.close()


class NodeProcess:
    """A ROS node (``rosrun``/``roslaunch`` or any command) run as a child process, stopped by PID.

    Args:
        cmd: the command line (list).
        env: environment (e.g. ``RosMaster.env``).
        log_path: file for its stdout and stderr.
    """

    def __init__(self, cmd, env, log_path):
        self.cmd = cmd
        self.env = env
        self.log_path = log_path
        self.proc = None

    def start(self):
        self.log = open(self.log_path, "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(self.cmd, env=self.env, stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        return self

    @property
    def pid(self):
        return self.proc.pid

    def alive(self):
        return self.proc is not None and self.proc.poll() is None

    def output(self):
        """What the process printed so far."""
        with open(self.log_path) as f:
            return f.read()

    def wait_for_services(self, services, timeout=60.0):
        """Waits until the node offers every service (this process must be a ROS node).

        Raises:
            RuntimeError: the node exited, or a service did not appear in time; with the node's last output.
        """
        import rospy

        deadline = time.monotonic() + timeout
        for service in services:
            while True:
                if not self.alive():
                    raise RuntimeError(f"{self.cmd[0:4]} exited with {self.proc.returncode}:\n{self.output()[-4000:]}")
                try:
                    rospy.wait_for_service(service, 0.5)
                    break
                except rospy.ROSException:
                    if time.monotonic() > deadline:
                        raise RuntimeError(f"{self.cmd[0:4]} did not offer {service} within {timeout} s:\n"
                                           f"{self.output()[-4000:]}") from None
        return self

    def stop(self, timeout=10.0):
        if self.proc is None:
            return None
        code = stop_process(self.proc, timeout)
        self.log.close()
        return code


def clear_private_params(node_name):
    """Deletes the private parameters an earlier node of this name left on the parameter server."""
    import rospy

    if rospy.has_param(node_name):
        rospy.delete_param(node_name)


def wait_for(predicate, timeout=15.0, period=0.05):
    """Polls ``predicate()`` until it returns something truthy or ``timeout`` seconds pass; returns its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(period)
    return predicate()
