"""Several hosts on one machine, for integration tests across machines and link faults.

Each host is a Linux network namespace with one interface ``eth0``, an address on a private subnet and its own
ROS_HOME. The hosts are wired to a switch: a bridge in a namespace of its own, so nothing is added to the
machine's own network (no interface, route or firewall rule outside the namespaces). Every host resolves every
host's name (``/etc/netns/<namespace>/hosts``, which ``ip netns exec`` puts in place of ``/etc/hosts``).

Commands run inside a host through ``ip netns exec`` with the project's environment (this process's: the venv
python, the devel space) and the host's ROS variables, as a user sets them on a robot: ``ROS_MASTER_URI`` naming
the master's host, and ``ROS_IP`` or ``ROS_HOSTNAME`` (the host's choice). ``cut(host)`` pulls the host's cable:
its port on the switch goes down, the host sees no carrier, packets either way are lost and nobody gets an error
(a real cable, or a dead switch port); ``restore(host)`` plugs it back. ``cut(host, "ifdown")`` takes the host's
own interface down instead: its routes go and its sends fail at once with "Network is unreachable".

``close()`` stops every process started here (by PID), kills what is left in the namespaces and deletes them;
a new network also removes what a killed test run left behind (its namespaces are named after its PID).

Needs root, iproute2 (``ip``) and a root directory that is a mount point (``ip netns exec`` makes the host's
mount namespace a slave of ``/``: in a chroot, such as ``shared/tools/fresh-debian.sh`` makes, it cannot);
:func:`unavailable_reason` says why not, :class:`NetnsUnavailable` is raised with the kernel's answer when a
namespace cannot be made, and :func:`require_namespaces` is what test fixtures call.

.. code-block:: python

    with VirtualNetwork(["host_a", "host_b"], tmp_dir, master="host_a", advertise={"host_b": "hostname"}) as net:
        a, b = net.host("host_a"), net.host("host_b")
        net.start_master()                               # roscore on host_a:11311
        b.start(["rosrun", "my_pkg", "my_node"], "my_node")
        print(a.run(["rosnode", "list"]).stdout)
        net.cut("host_b"); ...; net.restore("host_b")
"""

import itertools
import os
import re
import shutil
import signal
import subprocess
import sys

from skiros2_common.testing import NodeProcess

PREFIX = "skiros2-net"
"""Namespaces made here are named ``<PREFIX>-<pid>-<n>-<host>`` (``<n>`` counts the networks of the process)."""

MASTER_PORT = 11311
_counter = itertools.count(1)
_NAME = re.compile(r"^[a-z][a-z0-9_-]{0,30}$")


class NetnsUnavailable(RuntimeError):
    """This machine cannot make network namespaces (not root, no ``ip``, or the kernel refused)."""


def _ip(*args, check=True):
    """Runs ``ip ARGS``; returns the CompletedProcess (text). Raises NetnsUnavailable on failure when ``check``."""
    try:
        out = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=30)
    except FileNotFoundError:
        raise NetnsUnavailable("the `ip` command is missing: install iproute2 (apt-get install iproute2)") from None
    if check and out.returncode != 0:
        raise NetnsUnavailable(f"`ip {' '.join(args)}` failed ({out.returncode}): {out.stderr.strip()}")
    return out


def root_is_mount_point():
    """Whether this process's ``/`` is a mount point (False in a chroot into a plain directory)."""
    try:
        with open("/proc/self/mountinfo") as f:
            return any(line.split()[4] == "/" for line in f if len(line.split()) > 4)
    except OSError:
        return False


def _machine_reason():
    """Why this machine cannot have network namespaces by its nature (a sentence), or None."""
    if os.geteuid() != 0:
        return "network namespaces need root (`ip netns add` is refused to other users)"
    if not root_is_mount_point():
        return ("`/` is not a mount point here (a chroot): `ip netns exec` cannot make its mount namespace; "
                "run these tests on a machine, VM or container root")
    return None


def unavailable_reason():
    """Why network namespaces cannot be used here (a sentence), or None when they can."""
    reason = _machine_reason()
    if reason is not None:
        return reason
    if shutil.which("ip") is None:
        return "the `ip` command is missing: install iproute2"
    name = f"{PREFIX}-{os.getpid()}-probe"
    try:
        _ip("netns", "add", name)
    except NetnsUnavailable as exc:
        return str(exc)
    _ip("netns", "del", name, check=False)
    return None


def require_namespaces():
    """For test fixtures: skips the test where this machine cannot have network namespaces by its nature (not
    root; a chroot), fails it (AssertionError with the kernel's answer) where they should work but are refused."""
    import pytest

    reason = _machine_reason()
    if reason is not None:
        pytest.skip(reason)
    reason = unavailable_reason()
    assert reason is None, f"this machine refuses network namespaces: {reason}"


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _namespaces():
    out = _ip("netns", "list", check=False)
    return [line.split()[0] for line in out.stdout.splitlines() if line.strip()]


def _kill_namespace_processes(netns):
    """SIGKILLs what still runs in ``netns`` (only processes started in our namespaces can be there)."""
    out = _ip("netns", "pids", netns, check=False)
    for pid in (int(p) for p in out.stdout.split() if p.isdigit()):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _remove_namespace(netns):
    _kill_namespace_processes(netns)
    _ip("netns", "del", netns, check=False)
    shutil.rmtree(os.path.join("/etc/netns", netns), ignore_errors=True)


def remove_stale_namespaces():
    """Deletes the namespaces of test runs whose process is gone (killed before it could clean up)."""
    pattern = re.compile(rf"^{re.escape(PREFIX)}-(\d+)-")
    for netns in _namespaces():
        match = pattern.match(netns)
        if match and int(match.group(1)) != os.getpid() and not _pid_alive(int(match.group(1))):
            _remove_namespace(netns)


class Host:
    """One host of a :class:`VirtualNetwork`: a network namespace with an address, a name and a ROS_HOME.

    Attributes:
        name: the host name (every host of the network resolves it).
        netns: the namespace's name.
        address: its IPv4 address on the network.
        ros_home: its ROS_HOME folder.
        advertise: ``"ip"`` (ROS_IP=address) or ``"hostname"`` (ROS_HOSTNAME=name): how its nodes name themselves.
    """

    def __init__(self, network, name, netns, address, ros_home, advertise):
        self.network = network
        self.name = name
        self.netns = netns
        self.address = address
        self.ros_home = ros_home
        self.advertise = advertise
        self._processes = []

    def __repr__(self):
        return f"Host({self.name!r}, {self.address}, netns={self.netns!r})"

    def env(self, extra=None):
        """This process's environment with the host's ROS variables (and ``extra`` on top)."""
        env = dict(os.environ)
        env.pop("ROS_IP", None)
        env.pop("ROS_HOSTNAME", None)
        if self.advertise == "hostname":
            env["ROS_HOSTNAME"] = self.name
        else:
            env["ROS_IP"] = self.address
        env.update(ROS_MASTER_URI=self.network.master_uri, ROS_HOME=self.ros_home, PYTHONUNBUFFERED="1")
        env.update(extra or {})
        return env

    def command(self, cmd):
        """``cmd`` (a list) as a command line that runs it inside the host."""
        return ["ip", "netns", "exec", self.netns, *cmd]

    def start(self, cmd, name, env=None):
        """Starts ``cmd`` in the host as a child process (its own process group, output in ``<ros_home>/<name>.log``).

        Returns:
            NodeProcess: stopped by :meth:`VirtualNetwork.close` at the latest.
        """
        log = os.path.join(self.ros_home, f"{name}.log")
        proc = NodeProcess(self.command(cmd), env or self.env(), log).start()
        self._processes.append(proc)
        return proc

    def run(self, cmd, timeout=60.0, env=None):
        """Runs ``cmd`` in the host to its end; returns the CompletedProcess (text output).

        Raises:
            subprocess.TimeoutExpired: it ran longer than ``timeout`` seconds (it is killed).
        """
        return subprocess.run(self.command(cmd), env=env or self.env(), capture_output=True, text=True,
                              timeout=timeout, start_new_session=True)

    def python(self, code, *args, timeout=60.0):
        """Runs ``code`` with this process's Python interpreter in the host (``sys.argv[1:]`` = ``args``)."""
        return self.run([sys.executable, "-c", code, *map(str, args)], timeout=timeout)

    def stop_processes(self):
        for proc in reversed(self._processes):
            proc.stop()
        self._processes.clear()


_WAIT_FOR_MASTER = """
import sys
from skiros2_common.testing import master_is_up, wait_for
sys.exit(0 if wait_for(lambda: master_is_up(sys.argv[1]), float(sys.argv[2]), 0.1) else 1)
"""


class VirtualNetwork:
    """Hosts in network namespaces wired to one switch; see the module's docstring.

    Args:
        hosts: host names (lower case letters, digits, ``_`` and ``-``).
        base_dir: folder for the hosts' ROS_HOMEs (``<base_dir>/<host>``).
        master: the host whose address and port ``ROS_MASTER_URI`` names (default: the first).
        advertise: host name -> ``"ip"`` or ``"hostname"`` (default ``"ip"``).
        port: the master's port (each host has its own ports, so the default 11311 is always free).
    """

    def __init__(self, hosts, base_dir, master=None, advertise=None, port=MASTER_PORT):
        hosts = list(hosts)
        bad = [h for h in hosts if not _NAME.match(h)]
        if bad or not hosts or len(set(hosts)) != len(hosts):
            raise ValueError(f"host names must be distinct and match {_NAME.pattern}: {hosts}")
        self.id = f"{PREFIX}-{os.getpid()}-{next(_counter)}"
        self.subnet = f"10.213.{os.getpid() % 250 + 1}"
        self.switch = f"{self.id}-switch"
        self.port = port
        advertise = advertise or {}
        self.hosts = {}
        for i, name in enumerate(hosts):
            self.hosts[name] = Host(self, name, f"{self.id}-{name}", f"{self.subnet}.{i + 1}",
                                    os.path.join(base_dir, name), advertise.get(name, "ip"))
        self.master = self.hosts[master or hosts[0]]
        self.master_uri = f"http://{self.master.name}:{port}"
        self._made = []
        self._master_proc = None

    def __enter__(self):
        return self.create()

    def __exit__(self, *exc):
        self.close()

    def host(self, name):
        return self.hosts[name]

    def _port(self, host):
        return f"p-{host.name}"[:15]

    def create(self):
        """Makes the namespaces, the switch and the links; returns self.

        Raises:
            NetnsUnavailable: the kernel (or a missing ``ip``) refused; what was made is removed again.
        """
        remove_stale_namespaces()
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        return self

    def _create(self):
        hosts_file = "".join(f"{h.address} {h.name}\n" for h in self.hosts.values())
        hosts_file = f"127.0.0.1 localhost\n{hosts_file}"
        for netns in [self.switch] + [h.netns for h in self.hosts.values()]:
            _ip("netns", "add", netns)
            self._made.append(netns)
            _ip("-n", netns, "link", "set", "dev", "lo", "up")
        _ip("-n", self.switch, "link", "add", "name", "br0", "type", "bridge")
        _ip("-n", self.switch, "link", "set", "dev", "br0", "up")
        for host in self.hosts.values():
            os.makedirs(host.ros_home, exist_ok=True)
            etc = os.path.join("/etc/netns", host.netns)
            os.makedirs(etc, exist_ok=True)
            with open(os.path.join(etc, "hosts"), "w") as f:
                f.write(hosts_file)
            port = self._port(host)
            _ip("link", "add", "name", "eth0", "netns", host.netns, "type", "veth", "peer", "name", port,
                "netns", self.switch)
            _ip("-n", self.switch, "link", "set", "dev", port, "master", "br0")
            _ip("-n", self.switch, "link", "set", "dev", port, "up")
            _ip("-n", host.netns, "addr", "add", f"{host.address}/24", "dev", "eth0")
            _ip("-n", host.netns, "link", "set", "dev", "eth0", "up")

    def start_master(self, timeout=30.0):
        """Starts roscore on the master host (port :attr:`port`) and waits until it answers from that host.

        Raises:
            RuntimeError: it did not answer within ``timeout`` seconds (with roscore's output).
        """
        self._master_proc = self.master.start(["roscore", "-p", str(self.port)], "roscore")
        if self.master.python(_WAIT_FOR_MASTER, self.master_uri, timeout, timeout=timeout + 30).returncode != 0:
            raise RuntimeError(f"roscore on {self.master.name} did not answer at {self.master_uri} within "
                               f"{timeout} s:\n{self._master_proc.output()[-3000:]}")
        return self._master_proc

    def cut(self, name, mode="cable"):
        """Cuts host ``name`` off the network.

        Args:
            mode: ``"cable"``: its switch port goes down (no carrier on the host, packets lost, no error anywhere);
                ``"ifdown"``: its own interface goes down (its routes go, its sends fail with "Network is
                unreachable"; the others see lost packets).
        """
        host = self.hosts[name]
        if mode == "cable":
            _ip("-n", self.switch, "link", "set", "dev", self._port(host), "down")
        elif mode == "ifdown":
            _ip("-n", host.netns, "link", "set", "dev", "eth0", "down")
        else:
            raise ValueError(f"unknown cut mode {mode!r} (cable, ifdown)")

    def restore(self, name):
        """Plugs host ``name`` back in (undoes either kind of :meth:`cut`)."""
        host = self.hosts[name]
        _ip("-n", self.switch, "link", "set", "dev", self._port(host), "up")
        _ip("-n", host.netns, "link", "set", "dev", "eth0", "up")

    def link_state(self, name):
        """``ip -br link`` of host ``name``'s interface, as the host sees it (e.g. ``eth0@if3 UP ...``)."""
        return _ip("-n", self.hosts[name].netns, "-br", "link", "show", "dev", "eth0").stdout.strip()

    def close(self):
        """Stops every process started in the hosts (by PID), then removes the namespaces and the hosts files."""
        for host in self.hosts.values():
            host.stop_processes()
        self._master_proc = None
        for netns in reversed(self._made):
            _remove_namespace(netns)
        self._made.clear()
        for host in self.hosts.values():
            shutil.rmtree(os.path.join("/etc/netns", host.netns), ignore_errors=True)

    def leftovers(self):
        """Namespaces of this network that still exist (empty after :meth:`close`)."""
        return [n for n in _namespaces() if n.startswith(self.id + "-")]


__all__ = ["MASTER_PORT", "PREFIX", "Host", "NetnsUnavailable", "VirtualNetwork", "remove_stale_namespaces",
           "unavailable_reason"]
