"""The package works from a catkin install space: plugin.xml, the icons and the host are found through the installed
package (the original found its .ui files and icons only in the source tree)."""

import os
import shutil
import subprocess
import sys

import pytest

PACKAGE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

PROBE = """
import os, sys
from python_qt_binding.QtWidgets import QApplication
app = QApplication(["probe"])
import skiros2_gui, skiros2_gui.resources as r
from skiros2_gui.host.main import plugin_xml_path
print(skiros2_gui.__file__)
print(r.resource_folder())
print(plugin_xml_path())
for name in ("skiros", "serial", "parallel_ff", "robot"):
    assert not r.icon(name).isNull(), name
print("icons ok")
"""


@pytest.fixture(scope="module")
def install_space(tmp_path_factory):
    if shutil.which("catkin_make") is None:
        pytest.fail("catkin_make is missing: run skiros2/skiros2/scripts/setup.sh")
    ws = tmp_path_factory.mktemp("install_ws")
    (ws / "src").mkdir()
    os.symlink(PACKAGE, ws / "src" / "skiros2_gui")
    env = dict(os.environ, PYENV_VERSION="system")
    res = subprocess.run(["catkin_make", "-C", str(ws), "--source", str(ws / "src"), "--build", str(ws / "build"),
                          f"-DCATKIN_DEVEL_PREFIX={ws / 'devel'}", f"-DCMAKE_INSTALL_PREFIX={ws / 'install'}",
                          f"-DPYTHON_EXECUTABLE={sys.executable}", "-DCATKIN_ENABLE_TESTING=OFF", "install"],
                         cwd=str(ws), env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return ws / "install"


def installed_env(install):
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR="/tmp")
    env["PYTHONPATH"] = os.pathsep.join([str(install / "lib" / "python3" / "dist-packages"),
                                         env.get("PYTHONPATH", "")])
    env["ROS_PACKAGE_PATH"] = os.pathsep.join([str(install / "share"), env.get("ROS_PACKAGE_PATH", "")])
    return env


def test_icons_and_plugin_xml_come_from_the_install_space(install_space):
    res = subprocess.run([sys.executable, "-c", PROBE], env=installed_env(install_space), capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stdout + res.stderr
    module, resources, plugin_xml, ok = res.stdout.strip().splitlines()[-4:]
    for path in (module, resources, plugin_xml):
        assert path.startswith(str(install_space)), (path, install_space)
        assert not path.startswith(PACKAGE)
    assert ok == "icons ok"


def test_the_installed_host_lists_the_plugins(install_space):
    host = install_space / "lib" / "skiros2_gui" / "skiros_gui"
    res = subprocess.run([sys.executable, str(host), "--list"], env=installed_env(install_space),
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "skiros2_gui.gui.Skiros" in res.stdout and "skiros2_gui.plugins.LogsPlugin" in res.stdout
