"""skiros2_common.testing_netns: hosts in network namespaces, what a cut does, and that nothing is left behind."""

import os
import subprocess
import sys

import pytest

# In host B: connect to host A's port (argv[1], argv[2]) with a timeout (argv[3]); print "ok" or the error.
CONNECT = """
import socket, sys
try:
    socket.create_connection((sys.argv[1], int(sys.argv[2])), timeout=float(sys.argv[3])).close()
    print("ok")
except OSError as exc:
    print(type(exc).__name__, exc.errno)
"""

# In host A: accept connections on argv[1] until killed.
LISTEN = """
import socket, sys
s = socket.create_server(("", int(sys.argv[1])))
print("listening", flush=True)
while True:
    s.accept()[0].close()
"""


@pytest.fixture
def net(tmp_path):
    from skiros2_common import testing_netns

    testing_netns.require_namespaces()  # skips where impossible by nature (not root, a chroot); CI runs them as root
    network = testing_netns.VirtualNetwork(["host-a", "host-b"], str(tmp_path), advertise={"host-b": "hostname"})
    try:
        yield network.create()
    finally:
        network.close()
        assert network.leftovers() == []


def listening(net):
    from skiros2_common.testing import wait_for

    server = net.host("host-a").start([sys.executable, "-c", LISTEN, "7000"], "listen")
    assert wait_for(lambda: "listening" in server.output(), 30), server.output()
    return server


def connect(net, timeout=1.0):
    return net.host("host-b").python(CONNECT, "host-a", 7000, timeout).stdout.strip()


def test_hosts_resolve_each_other_and_get_their_ros_variables(net):
    a, b = net.host("host-a"), net.host("host-b")
    assert net.master_uri == "http://host-a:11311"
    assert a.env()["ROS_IP"] == a.address and "ROS_HOSTNAME" not in a.env()
    assert b.env()["ROS_HOSTNAME"] == "host-b" and "ROS_IP" not in b.env()
    assert a.env()["ROS_HOME"] != b.env()["ROS_HOME"]
    assert b.run(["getent", "hosts", "host-a"]).stdout.split() == [a.address, "host-a"]
    assert a.run(["getent", "hosts", "host-b"]).stdout.split() == [b.address, "host-b"]
    assert a.run(["ip", "-4", "-o", "addr", "show", "dev", "eth0"]).stdout.split()[3] == f"{a.address}/24"


def test_a_cable_cut_loses_packets_silently_and_restore_brings_them_back(net):
    listening(net)
    assert connect(net) == "ok"
    net.cut("host-b")
    assert "NO-CARRIER" in net.link_state("host-b")
    assert connect(net) == "TimeoutError None"             # no error, no answer: as a pulled cable
    net.restore("host-b")
    assert connect(net, 10.0) == "ok"


def test_an_interface_taken_down_fails_its_sends_at_once(net):
    listening(net)
    net.cut("host-b", "ifdown")
    assert net.link_state("host-b").split()[1] == "DOWN"
    assert connect(net).startswith("OSError 101")             # ENETUNREACH: B has no route any more
    net.restore("host-b")
    assert connect(net, 10.0) == "ok"


def test_the_master_runs_on_its_host_and_answers_from_the_other(net):
    net.start_master()
    out = net.host("host-b").run(["rosnode", "list"], timeout=60)
    assert out.returncode == 0 and "/rosout" in out.stdout, out.stderr


def test_close_stops_the_processes_and_removes_the_namespaces(tmp_path):
    from skiros2_common import testing_netns

    testing_netns.require_namespaces()
    network = testing_netns.VirtualNetwork(["host-x"], str(tmp_path)).create()
    proc = network.host("host-x").start(["sleep", "600"], "sleeper")
    netns = network.host("host-x").netns
    assert netns in subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    network.close()
    assert not proc.alive()
    assert network.leftovers() == []
    assert not os.path.exists(os.path.join("/etc/netns", netns))


def test_namespaces_of_a_killed_run_are_removed_by_the_next(tmp_path):
    from skiros2_common import testing_netns

    if os.geteuid() != 0:
        pytest.skip("network namespaces need root (ip netns add); CI runs the tests as root")
    dead = subprocess.Popen(["true"])
    dead.wait()                                               # a pid that no longer runs
    stale = f"{testing_netns.PREFIX}-{dead.pid}-1-host-a"
    subprocess.run(["ip", "netns", "add", stale], check=True)
    try:
        testing_netns.remove_stale_namespaces()
        assert stale not in subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    finally:
        subprocess.run(["ip", "netns", "del", stale], capture_output=True)


def test_bad_host_names_are_refused(tmp_path):
    from skiros2_common.testing_netns import VirtualNetwork

    for hosts in ([], ["Host A"], ["a", "a"], ["x" * 40]):
        with pytest.raises(ValueError, match="host names"):
            VirtualNetwork(hosts, str(tmp_path))
