"""Workspace-wide pytest fixtures: a real roscore on a free port, a test node, child ROS nodes.

Unit tests need none of these; integration tests ask for ``ros_node`` (the test process becomes a
ROS node connected to a fresh master) and ``start_node`` (start a node or launch file as a child
process; it is stopped by PID at the end of the test).
"""

import importlib
import os

import pytest

try:  # property-based tests keep no example database and write nothing into the source tree
    import tempfile

    from hypothesis import settings as _hypothesis_settings
    from hypothesis.configuration import set_hypothesis_home_dir

    set_hypothesis_home_dir(os.path.join(tempfile.gettempdir(), f"skiros2-hypothesis-{os.getuid()}"))
    _hypothesis_settings.register_profile("skiros2", database=None)
    _hypothesis_settings.load_profile("skiros2")
except ImportError:
    pass

# pytest's importlib mode names a test module after its path from the root (skiros2_msgs.test.x) and
# inserts the missing parents into sys.modules as empty namespace modules, which would shadow the
# real packages of the devel space. Importing the real packages first keeps them.
for _package in ("skiros2_msgs", "skiros2_common", "skiros2_world_model", "skiros2_skill", "skiros2_task",
                 "skiros2_gui", "skiros2_std_skills", "skiros2_std_reasoners", "skiros2_examples"):
    try:
        importlib.import_module(_package)
    except ImportError:
        pass


@pytest.fixture(scope="session")
def ros_master(tmp_path_factory):
    """A roscore for this test session; the test process's environment points to it."""
    from skiros2_common.testing import RosMaster

    master = RosMaster(str(tmp_path_factory.mktemp("ros_home"))).start()
    saved = {k: os.environ.get(k) for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_HOSTNAME")}
    os.environ.update({k: v for k, v in master.env.items() if k in saved})
    os.environ.pop("ROS_HOSTNAME", None)
    yield master
    master.stop()
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@pytest.fixture(scope="session")
def ros_node(ros_master):
    """Makes the test process a ROS node (once per session: rospy allows one init_node per process)."""
    import rospy

    rospy.init_node("skiros2_tests", anonymous=True, disable_signals=True)
    yield ros_master
    rospy.signal_shutdown("tests done")


@pytest.fixture
def start_node(ros_master, tmp_path):
    """``start_node(cmd_list, name)`` starts a child process on the session master; stopped after the test."""
    from skiros2_common.testing import NodeProcess

    started = []

    def _start(cmd, name="node", env=None):
        proc = NodeProcess(list(cmd), dict(env or ros_master.env), str(tmp_path / f"{name}.log")).start()
        started.append(proc)
        return proc

    yield _start
    for proc in reversed(started):
        proc.stop()
