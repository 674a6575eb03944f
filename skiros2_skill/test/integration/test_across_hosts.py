"""The stack across two machines, and a link that fails: two hosts in network namespaces on this machine.

Host ``host-a`` (ROS_IP) runs roscore, the world model and the task manager (``skiros.launch`` without a skill
manager); host ``host-b`` (ROS_HOSTNAME, resolved through the hosts' /etc/hosts) runs the skill manager of
``test_robot`` (``skill_mgr.launch``); the two are wired to one switch (skiros2_common.testing_netns). Everything
is driven from host A with the tools a user has there: the ``skill`` CLI, ``edit_scene``, ``simple_query``.

Covers: a task runs end to end across the hosts (the robot on B is registered in the world model on A, its write
is acknowledged and there); a cut of B's link during a task (the cable pulled, or B's interface taken down) for a
few seconds: the task ends in success, the CLI says when it lost and regained the manager, the manager runs new
tasks, sees what host A changed meanwhile, the task manager finds it again, and every acknowledged world-model
change is there; a cut longer than the CLI's ``--link-timeout``: the CLI says the connection is lost and that the
task may still run there (exit 2, it does not hang), and after the restore the manager is usable and the task
has ended on its own; the manager's process killed on host B: the CLI says so at once, roslaunch respawns the
manager, which takes its robot back and runs tasks.
"""

import os
import re
import time

import pytest

from skiros2_common.testing import wait_for

HERE = os.path.dirname(os.path.abspath(__file__))
LIB = os.path.join(HERE, "lib")
ROBOT = "test_robot"
SKILLS = ["wait", "mark", "who_am_i"]
CUT_SECONDS = 5.0  # "a few seconds": longer than the task manager's discovery (2 s) and the CLI's probe (2 s)
LONG = 90.0  # s: bound on any wait for the stack (a loaded 2-core machine)


class Stack:
    """The two hosts and what runs on them; ``acknowledged`` lists the marks whose task reported success."""

    def __init__(self, net, a_launch, b_launch):
        self.net = net
        self.a, self.b = net.host("host-a"), net.host("host-b")
        self.a_launch, self.b_launch = a_launch, b_launch
        self.acknowledged = []
        self.robot_id = None  # the robot of host B's manager, as its skills see it

    def skill(self, *args, timeout=LONG):
        """``rosrun skiros2_skill skill ARGS --manager test_robot`` on host A, to its end."""
        return self.a.run(["rosrun", "skiros2_skill", "skill", *args, "--manager", ROBOT, "--wait", "60"],
                          timeout=timeout)

    def start_skill(self, name, *args):
        """The same, as a process that runs on while the test goes on."""
        cmd = ["rosrun", "skiros2_skill", "skill", "run", *args, "--manager", ROBOT, "--wait", "60"]
        return self.a.start(cmd, name)

    def run_ok(self, *args):
        out = self.skill("run", *args)
        assert out.returncode == 0 and re.search(r"task \d+: Success", out.stdout), (args, out.stdout, out.stderr)
        return out.stdout

    def marks(self):
        """The values of skiros:Scene-0's skiros:NetMark, read from host A through the world model."""
        out = self.a.run(["rosrun", "skiros2_world_model", "simple_query", "--timeout", "30",
                          "SELECT ?v WHERE { skiros:Scene-0 skiros:NetMark ?v }"], timeout=LONG)
        assert out.returncode == 0, out.stderr
        return [line.strip() for line in out.stdout.splitlines() if line.strip()]

    def mark(self, value, *extra):
        self.run_ok("mark", "Target=skiros:Scene-0", f"Mark={value}", *extra)
        self.acknowledged.append(value)

    def rename_robot(self, label):
        """Sets the robot's label from host A (edit_scene); returns once the world model acknowledged it."""
        out = self.a.run(["rosrun", "skiros2_world_model", "edit_scene", "--timeout", "30", "set", self.robot_id,
                          "--label", label], timeout=LONG)
        assert out.returncode == 0, out.stderr

    def who_am_i(self):
        out = self.run_ok("who_am_i")
        match = re.search(r"robot=(\S+) label=(\S+)", out)
        assert match, out
        return match.group(1), match.group(2)


def wait_output(proc, pattern, timeout=LONG):
    """Waits until ``proc`` printed something matching ``pattern``; returns the match."""
    found = wait_for(lambda: re.search(pattern, proc.output()), timeout, 0.05)
    assert found, f"{pattern!r} not seen within {timeout} s:\n{proc.output()[-3000:]}"
    return found


def finished(proc, timeout=LONG):
    """Waits until ``proc`` exits; returns its exit code."""
    assert wait_for(lambda: not proc.alive(), timeout, 0.1), f"still running after {timeout} s:\n{proc.output()}"
    return proc.proc.returncode


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    from skiros2_common import testing_netns

    testing_netns.require_namespaces()  # skips where impossible by nature (not root, a chroot); CI runs them as root
    base = tmp_path_factory.mktemp("hosts")
    workspace = base / "workspace"
    workspace.mkdir()
    net = testing_netns.VirtualNetwork(["host-a", "host-b"], str(base), master="host-a",
                                       advertise={"host-a": "ip", "host-b": "hostname"})
    try:
        net.create()
        net.start_master()
        a, b = net.host("host-a"), net.host("host-b")
        a_launch = a.start(["roslaunch", "skiros2", "skiros.launch", "skill_mgr_on:=false", "markers:=false",
                            f"workspace_dir:={workspace}"], "skiros_host_a")
        b_env = b.env({"PYTHONPATH": LIB + os.pathsep + os.environ.get("PYTHONPATH", "")})
        b_launch = b.start(["roslaunch", "skiros2", "skill_mgr.launch", f"robot_name:={ROBOT}",
                            "libraries_list:=[skiros2_std_skills, skiros2_skill_ros_test_lib]",
                            f"skill_list:=[{', '.join(SKILLS)}]"], "skill_mgr_host_b", env=b_env)
        stack = Stack(net, a_launch, b_launch)
        listed = stack.skill("list")
        assert listed.returncode == 0, (listed.stderr, b_launch.output()[-3000:], a_launch.output()[-3000:])
        assert all(f"  {s} (" in listed.stdout for s in SKILLS), listed.stdout
        wait_output(a_launch, rf"skill manager /{ROBOT} active")  # the task manager found it
        stack.robot_id, label = stack.who_am_i()
        assert label == f"skiros:{ROBOT}"
        yield stack
    finally:
        net.close()
        assert net.leftovers() == [], net.leftovers()


def test_nodes_name_themselves_as_their_host_says(stack):
    out = stack.a.run(["rosnode", "list", "-a"], timeout=LONG)
    assert out.returncode == 0, out.stderr
    uris = dict(reversed(line.split()) for line in out.stdout.splitlines() if len(line.split()) == 2)
    assert uris[f"/{ROBOT}"].startswith("http://host-b:"), uris           # ROS_HOSTNAME on host B
    assert uris["/wm"].startswith(f"http://{stack.a.address}:"), uris     # ROS_IP on host A
    assert uris["/tm"].startswith(f"http://{stack.a.address}:"), uris


def test_a_task_runs_end_to_end_across_the_hosts(stack):
    assert stack.robot_id.startswith("cora:Robot-")                # who_am_i ran on B with its robot (fixture)
    stack.mark("before-cuts")
    assert stack.marks() == ["before-cuts"]


@pytest.mark.parametrize("mode", ["cable", "ifdown"])
def test_a_task_outlives_a_cut_of_the_link(stack, mode):
    # the write of `mark` comes 3 s into the task: inside the cut, so it waits for the link
    # on host B, a user follows a local task through the cut (the master is on the other side of it)
    local = stack.b.start(["rosrun", "skiros2_skill", "skill", "run", "wait", f"Duration={CUT_SECONDS + 4:g}",
                           "--manager", ROBOT, "--wait", "60"], f"local_wait_{mode}")
    wait_output(local, r"wait: Running")
    cli = stack.start_skill(f"mark_{mode}", "mark", "Target=skiros:Scene-0", f"Mark=during-{mode}", "Duration=3")
    tid = wait_output(cli, r"task (\d+) on /test_robot").group(1)
    wait_output(cli, r"mark: Running")
    gone_before = stack.a_launch.output().count(f"skill manager /{ROBOT} is gone")
    active_before = stack.a_launch.output().count(f"skill manager /{ROBOT} active")
    stack.net.cut("host-b", mode)
    try:
        assert "NO-CARRIER" in stack.net.link_state("host-b") or "DOWN" in stack.net.link_state("host-b")
        renamed = f"skiros:robot_after_{mode}"
        stack.rename_robot(renamed)                               # acknowledged by the world model during the cut
        time.sleep(CUT_SECONDS)
    finally:
        stack.net.restore("host-b")
    assert finished(cli) == 0, cli.output()
    out = cli.output()
    assert f"task {tid}: Success" in out, out
    if "connection to /test_robot lost" in out:                  # the CLI noticed the cut: it says it is over
        assert "/test_robot answers again" in out, out
    stack.acknowledged.append(f"during-{mode}")
    assert finished(local) == 0 and "connection to /test_robot lost" not in local.output(), local.output()
    # the manager is usable again, and sees what host A changed while it was cut off (its cache follows the world
    # model's change stream, which resumes when TCP retransmits: some seconds after the restore at most)
    seen = []
    assert wait_for(lambda: seen.append(stack.who_am_i()) or seen[-1] == (stack.robot_id, renamed), LONG, 0.5), seen
    stack.rename_robot(f"skiros:{ROBOT}")                        # a manager finds its robot by label at start
    stack.run_ok("wait", "Duration=0.5")
    stack.mark(f"after-{mode}")
    assert sorted(stack.marks()) == sorted(stack.acknowledged)   # nothing acknowledged is lost, nothing doubled
    # the task manager (host A) lost the manager during the cut and found it again
    assert wait_for(lambda: stack.a_launch.output().count(f"skill manager /{ROBOT} is gone") > gone_before, LONG)
    assert wait_for(lambda: stack.a_launch.output().count(f"skill manager /{ROBOT} active") > active_before, LONG)


def test_the_cli_reports_a_lost_manager_and_the_manager_recovers(stack):
    cli = stack.start_skill("mark_lost", "mark", "Target=skiros:Scene-0", "Mark=unconfirmed", "Duration=2",
                            "--link-timeout", "3")
    tid = wait_output(cli, r"task (\d+) on /test_robot").group(1)
    wait_output(cli, r"mark: Running")
    stack.net.cut("host-b")
    try:
        code = finished(cli, 60)                                 # the cut lasts until the CLI gave up
    finally:
        stack.net.restore("host-b")
    out = cli.output()
    assert code == 2, out
    assert re.search(r"connection to /test_robot lost: its node at http://host-b:\d+/ does not answer", out), out
    assert f"task {tid}: no connection to /test_robot for" in out and "may still run there" in out, out
    assert f"skill stop {tid} --manager /test_robot" in out, out
    # the task went on on host B and ended there by itself (its write waited for the link)
    wait_output(stack.b_launch, rf"task {tid} ended: Success")
    stack.run_ok("wait", "Duration=0.5")
    marks = stack.marks()
    assert sorted(m for m in marks if m != "unconfirmed") == sorted(stack.acknowledged), marks
    assert marks.count("unconfirmed") == 1, marks


def test_a_crashed_manager_is_reported_at_once_and_comes_back(stack):
    import signal

    cli = stack.start_skill("wait_crash", "wait", "Duration=60")
    tid = wait_output(cli, r"task (\d+) on /test_robot").group(1)
    wait_output(cli, r"wait: Running")
    starts = re.findall(r"process\[test_robot-\d+\]: started with pid \[(\d+)\]", stack.b_launch.output())
    os.kill(int(starts[-1]), signal.SIGKILL)                     # roslaunch on host B respawns it
    assert finished(cli, 60) == 2, cli.output()
    assert re.search(rf"lost the skill manager /test_robot: .*(refuses connections|restarted).*task {tid} ended",
                     cli.output()), cli.output()
    started = r"process\[test_robot-\d+\]: started with pid"
    assert wait_for(lambda: len(re.findall(started, stack.b_launch.output())) > len(starts), LONG)
    assert stack.skill("list").returncode == 0                   # the respawned manager is there again
    assert stack.who_am_i() == (stack.robot_id, f"skiros:{ROBOT}")  # with the same robot
    stack.run_ok("wait", "Duration=0.5")
    marks = stack.marks()
    assert sorted(m for m in marks if m != "unconfirmed") == sorted(stack.acknowledged), marks
