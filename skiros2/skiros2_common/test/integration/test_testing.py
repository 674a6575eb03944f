"""skiros2_common.testing: the roscore fixture finds a port of its own even when another master holds its first."""


def test_master_moves_off_a_port_another_master_holds(ros_master, tmp_path):
    from skiros2_common.testing import RosMaster, master_pid, parent_pid, wait_for

    master = RosMaster(str(tmp_path / "ros_home"))
    master.port, master.uri = ros_master.port, ros_master.uri    # as if a parallel run took the port meanwhile
    master.start()
    try:
        assert master.port != ros_master.port and master.uri in master.env["ROS_MASTER_URI"]
        ours = master_pid(master.uri)
        assert parent_pid(ours) == master.proc.pid
    finally:
        master.stop()
    assert wait_for(lambda: parent_pid(ours) is None, timeout=15.0)    # its rosmaster is gone too (no orphan)
    assert parent_pid(master_pid(ros_master.uri)) == ros_master.proc.pid   # the other master is untouched
