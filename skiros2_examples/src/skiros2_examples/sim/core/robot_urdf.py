"""The URDF of a mobile Panda, generated at start: pybullet_data's Franka Panda on a platform that moves on three
virtual joints (x, y, yaw) from ``map``, with a camera on a mast.

The virtual joints make a holonomic base that drives precisely (a wheeled base with the arm on it pitches and
drifts in pybullet). Every link and joint name gets the robot's prefix (``mobile_panda/panda_link0``), so that
several robots share one tf tree; mesh paths become ``file://`` absolute paths, which pybullet, RViz and
robot_state_publisher all resolve (the Panda's own ``package://meshes/...`` paths resolve nowhere here).
"""

import os
import xml.etree.ElementTree as ET

__all__ = ["ARM_JOINTS", "BASE_JOINTS", "FINGER_JOINTS", "MOUNT", "RobotFrames", "mobile_panda_urdf"]

BASE_JOINTS = ("base_x", "base_y", "base_yaw")
"""The virtual joints of the base (without prefix): x and y prismatic, yaw revolute, in map."""
ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
"""The Panda's seven arm joints."""
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
"""The two finger joints (0 to 0.04 m each; the second mimics the first in the URDF, the simulator drives both)."""

PLATFORM_SIZE = (0.6, 0.5, 0.35)
"""The platform box (x, y, z); ``base_link`` is the centre of its bottom, on the floor."""
MOUNT = (0.18, 0.0, PLATFORM_SIZE[2])
"""Where ``panda_link0`` sits in ``base_link``."""
CAMERA = ((-0.15, 0.0, 1.25), (0.0, 0.55, 0.0))
"""The camera link in ``base_link``: position and roll/pitch/yaw (looking forward and down)."""


class RobotFrames:
    """The names of a robot's frames (tf frames and URDF links) for a prefix such as ``mobile_panda/``."""

    def __init__(self, prefix):
        self.prefix = prefix
        self.base = f"{prefix}base_link"
        self.arm_base = f"{prefix}panda_link0"
        self.hand = f"{prefix}panda_hand"
        self.tool = f"{prefix}panda_grasptarget"
        self.camera = f"{prefix}camera_link"


def _data_path():
    import pybullet_data  # only the data folder: no pybullet import

    return pybullet_data.getDataPath()


def _inertial(parent, mass, ixx=0.01):
    inertial = ET.SubElement(parent, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{mass}")
    ET.SubElement(inertial, "inertia", ixx=f"{ixx}", ixy="0", ixz="0", iyy=f"{ixx}", iyz="0", izz=f"{ixx}")


def _box_link(robot, name, size, z, rgba, mass, collision=True):
    link = ET.SubElement(robot, "link", name=name)
    _inertial(link, mass, ixx=mass * 0.05)
    for tag in ("visual", "collision") if collision else ("visual",):
        part = ET.SubElement(link, tag)
        ET.SubElement(part, "origin", xyz=f"0 0 {z}", rpy="0 0 0")
        geometry = ET.SubElement(part, "geometry")
        ET.SubElement(geometry, "box", size=" ".join(f"{s}" for s in size))
        if tag == "visual":
            material = ET.SubElement(part, "material", name=f"{name}_material")
            ET.SubElement(material, "color", rgba=rgba)
    return link


def _joint(robot, name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis=None, limit=None):
    joint = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(joint, "origin", xyz=xyz, rpy=rpy)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    if axis:
        ET.SubElement(joint, "axis", xyz=axis)
    if limit:
        ET.SubElement(joint, "limit", **limit)
    return joint


def mobile_panda_urdf(prefix, name="mobile_panda", data_path=None):
    """The URDF text of a mobile Panda whose names start with ``prefix`` (e.g. ``"mobile_panda/"``).

    Args:
        prefix: prepended to every link and joint name (tf frames), except the root ``map``.
        name: the robot's name in the URDF.
        data_path: pybullet_data's folder (default: the installed one).

    Returns:
        str: the URDF, with absolute ``file://`` mesh paths.
    """
    data = data_path or _data_path()
    panda = ET.parse(os.path.join(data, "franka_panda", "panda.urdf")).getroot()
    meshes = os.path.join(data, "franka_panda", "meshes")
    robot = ET.Element("robot", name=name)
    ET.SubElement(robot, "link", name="map")  # no inertial: KDL refuses a root link with one
    for child in ("base_x_link", "base_y_link"):
        link = ET.SubElement(robot, "link", name=prefix + child)
        _inertial(link, 1.0)
    _joint(robot, prefix + "base_x", "prismatic", "map", prefix + "base_x_link", axis="1 0 0",
           limit={"lower": "-100", "upper": "100", "effort": "10000", "velocity": "2"})
    _joint(robot, prefix + "base_y", "prismatic", prefix + "base_x_link", prefix + "base_y_link", axis="0 1 0",
           limit={"lower": "-100", "upper": "100", "effort": "10000", "velocity": "2"})
    sx, sy, sz = PLATFORM_SIZE
    _box_link(robot, prefix + "base_link", PLATFORM_SIZE, sz / 2, "0.25 0.3 0.35 1", 60.0)
    _joint(robot, prefix + "base_yaw", "continuous", prefix + "base_y_link", prefix + "base_link", axis="0 0 1",
           limit={"effort": "10000", "velocity": "3"})
    (cx, cy, cz), (cr, cp, cyaw) = CAMERA
    _box_link(robot, prefix + "camera_mast", (0.04, 0.04, cz - sz), (cz - sz) / 2, "0.2 0.2 0.2 1", 1.0,
              collision=False)
    _joint(robot, prefix + "camera_mast_joint", "fixed", prefix + "base_link", prefix + "camera_mast",
           xyz=f"{cx} {cy} {sz}")
    _box_link(robot, prefix + "camera_link", (0.05, 0.12, 0.04), 0.0, "0.1 0.1 0.1 1", 0.2, collision=False)
    _joint(robot, prefix + "camera_joint", "fixed", prefix + "base_link", prefix + "camera_link",
           xyz=f"{cx} {cy} {cz}", rpy=f"{cr} {cp} {cyaw}")
    for element in panda:
        if element.tag not in ("link", "joint"):
            continue
        element.set("name", prefix + element.get("name"))
        for ref in element.iter():
            if ref.tag in ("parent", "child"):
                ref.set("link", prefix + ref.get("link"))
            elif ref.tag == "mimic":
                ref.set("joint", prefix + ref.get("joint"))
            elif ref.tag == "mesh":
                ref.set("filename", "file://" + os.path.join(meshes, ref.get("filename").split("meshes/", 1)[1]))
        robot.append(element)
    mx, my, mz = MOUNT
    _joint(robot, prefix + "arm_mount", "fixed", prefix + "base_link", prefix + "panda_link0", xyz=f"{mx} {my} {mz}")
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
