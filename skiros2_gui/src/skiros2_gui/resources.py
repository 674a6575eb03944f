"""Files installed with the package (icons), found through the package, never through the source tree.

``resource/`` is installed to the package's share folder by ``catkin install`` and found with ``rospkg``
(in a devel space that is the package's folder on ``ROS_PACKAGE_PATH``, in an install space
``share/skiros2_gui``), as rqt plugins find their ``.ui`` files.
"""

from __future__ import annotations

import functools
import os

import rospkg

__all__ = ["ResourceNotFound", "icon", "icon_path", "processor_icon", "resource_folder"]

PACKAGE = "skiros2_gui"


class ResourceNotFound(LookupError):
    """The package's resource folder or a file in it is missing (the message says where it looked)."""


@functools.lru_cache(maxsize=1)
def resource_folder():
    """The ``resource`` folder of the installed package."""
    try:
        path = os.path.join(rospkg.RosPack().get_path(PACKAGE), "resource")
    except rospkg.ResourceNotFound:
        raise ResourceNotFound(f"ROS does not know the package {PACKAGE} (ROS_PACKAGE_PATH="
                               f"{os.environ.get('ROS_PACKAGE_PATH', '')}): source the workspace's setup file") from None
    if not os.path.isdir(path):
        raise ResourceNotFound(f"{PACKAGE} has no resource folder at {path}: reinstall the package")
    return path


def icon_path(name):
    """The path of ``resource/icons/<name>.svg``."""
    path = os.path.join(resource_folder(), "icons", f"{name}.svg")
    if not os.path.isfile(path):
        raise ResourceNotFound(f"The icon {name} is missing: {path}")
    return path


_PROCESSOR_ICONS = {"": "primitive", "->": "serial", "->*": "serial_star", "?": "selector", "?*": "selector_star",
                    "|ff|": "parallel_ff", "|fs|": "parallel_fs"}


def processor_icon_name(processor, is_root=False):
    """The icon name of a processor symbol (``->``, ``|ff|``, ``NoFail(->*)`` ...)."""
    if is_root:
        return "root"
    if processor in _PROCESSOR_ICONS:
        return _PROCESSOR_ICONS[processor]
    if "(" in processor:
        return "decorator"
    return "serial_star"


@functools.lru_cache(maxsize=64)
def icon(name):
    """A QIcon of ``resource/icons/<name>.svg`` (an empty icon, with a log line, when it is missing)."""
    from python_qt_binding.QtGui import QIcon

    try:
        return QIcon(icon_path(name))
    except ResourceNotFound as exc:
        import skiros2_common.tools.logger as log

        log.warn("skiros_gui", str(exc))
        return QIcon()


def processor_icon(processor, is_root=False):
    return icon(processor_icon_name(processor, is_root))
