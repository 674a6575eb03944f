"""``skiros2_skill.core`` is plain Python: none of its modules imports rospy or a message package."""

import pkgutil
import subprocess
import sys

import skiros2_skill.core

ROS_MODULES = ("rospy", "genpy", "skiros2_msgs", "std_msgs", "actionlib")


def test_no_core_module_imports_ros():
    modules = sorted(f"skiros2_skill.core.{m.name}" for m in pkgutil.iter_modules(skiros2_skill.core.__path__))
    assert "skiros2_skill.core.skill_manager" in modules and "skiros2_skill.core.skill_holder" in modules
    code = (f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m)\n"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {ROS_MODULES!r}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", f"core modules pulled in ROS modules: {out.stdout.strip()}"
