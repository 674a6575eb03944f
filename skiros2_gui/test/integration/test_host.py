"""The standalone host: ``rosrun skiros2_gui skiros_gui`` opens its window at once, even with no ROS master, and
keeps the plugins' settings in its file (written on Ctrl-C as on the close button)."""

import json
import os
import signal
import subprocess
import time

import pytest


def run_host(tmp_path, *args, master="http://127.0.0.1:9"):
    env = dict(os.environ, ROS_MASTER_URI=master, ROS_HOME=str(tmp_path), QT_QPA_PLATFORM="offscreen",
               XDG_RUNTIME_DIR="/tmp", PYTHONUNBUFFERED="1")
    log = open(tmp_path / "host.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(["rosrun", "skiros2_gui", "skiros_gui", *args], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)
    return proc, log


def wait_for_text(path, text, proc, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = path.read_text()
        if text in out:
            return out
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    return path.read_text()


@pytest.mark.parametrize("name, label, group", [
    ("gui.skiros", "SkiROS open", "plugin__skiros2_gui__Skiros__1"),
    ("world", "SkiROS2 World Model open", "host__skiros2_gui__SkirosWorldModel")])
def test_window_opens_without_a_master_and_saves_settings_on_ctrl_c(tmp_path, name, label, group):
    settings = tmp_path / "gui.json"
    proc, log = run_host(tmp_path, "-s", name, "--settings", str(settings))
    try:
        out = wait_for_text(tmp_path / "host.log", label, proc)
        assert label in out, out
        assert proc.poll() is None, out
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(20) == 0, (tmp_path / "host.log").read_text()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()
    out = (tmp_path / "host.log").read_text()
    assert "Traceback" not in out, out
    assert out.strip().splitlines()[-1].startswith("skiros_gui: closed; settings saved to")
    data = json.loads(settings.read_text())
    assert group in data, data
    assert any(g.startswith("host__") and "geometry" in v for g, v in data.items()), data


def test_an_unknown_plugin_name_lists_the_plugins_and_fails(tmp_path):
    proc, log = run_host(tmp_path, "-s", "nosuchplugin", "--settings", str(tmp_path / "s.json"))
    try:
        assert proc.wait(30) == 2
    finally:
        log.close()
    out = (tmp_path / "host.log").read_text()
    assert "No plugin matches 'nosuchplugin'" in out and "skiros2_gui/SkirosSkills" in out, out


def test_skiros_launch_gui_true_opens_the_gui_connected_to_the_system(ros_node, start_node, tmp_path):
    import rospy

    ns = "/gui_launch"
    env = dict(ros_node.env, ROS_NAMESPACE=ns, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR="/tmp",
               XDG_CONFIG_HOME=str(tmp_path / "config"))
    proc = start_node(["roslaunch", "--wait", "skiros2", "skiros.launch", "gui:=true",
                       "libraries_list:=[skiros2_std_skills]", "skill_list:=[wait]"], name="gui_launch", env=env)
    try:
        for text in ("SkiROS open", "World model connected", f"Skill managers: {ns}/test_robot"):
            out = wait_for_text(tmp_path / "gui_launch.log", text, proc.proc, timeout=90)
            assert text in out, out[-3000:]
        code = proc.stop()
        out = proc.output()
        assert code == 0, out[-3000:]
        assert "skiros_gui: closed; settings saved to" in out
        assert (tmp_path / "config" / "skiros2" / "skiros_gui.json").exists()
        for bad in ("Traceback", "[FATAL]"):
            assert bad not in out, out[-3000:]
    finally:
        proc.stop()
        if rospy.has_param(ns):
            rospy.delete_param(ns)
