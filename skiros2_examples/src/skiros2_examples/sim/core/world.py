"""World files: the robots, workstations, containers, objects and obstacles of a simulation, in YAML.

::

    robots:
      - name: mobile_panda                  # tf prefix "mobile_panda/", ROS namespace /mobile_panda
        start: {x: 0.0, y: 0.0, yaw: 0.0}   # on the floor, in map
    workstations:
      - name: workstation_a
        model: table
        pose: {x: 1.2, y: 0.0, yaw: 0.0}    # the table on the floor, in map
        approach: {x: 0.45, y: 0.0, yaw: 0.0}   # where a robot parks to work here, in map
        containers:
          - name: tray_a
            model: tray
            pose: {x: -0.45, y: 0.0, yaw: 0.0}  # on the table top, in the workstation's frame
            safe: false                         # true: a place to put things down when stopped
            objects:
              - name: cube_red
                model: cube
                pose: {x: 0.0, y: 0.0, yaw: 0.3}  # on the container's floor, in its frame
                color: [0.8, 0.1, 0.1, 1.0]
    obstacles:                              # in the simulation only (the world model does not know them)
      - name: beam
        size: [0.3, 0.3, 0.02]
        pose: {x: 0.75, y: 0.0, z: 0.8, yaw: 0.0}   # its centre, in map
        enabled: true                       # false: loaded far away; the set_object_pose service brings it

Frames (the world model's scene uses the same): a workstation's frame is the centre of its table top, a
container's the centre of its base, an object's its centre. Omitted ``z`` values put a thing on the surface
below it; omitted ``yaw`` is 0. Names must be unique and usable as tf frame names.
"""

import math
import re
from dataclasses import dataclass, field

import yaml

from skiros2_common.core import geometry as geo

from .models import model

__all__ = ["Container", "Obstacle", "Planar", "RobotSpec", "SimObject", "Workstation", "World", "WorldError",
           "load_world", "parse_world"]

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


class WorldError(ValueError):
    """A world file that cannot be used; the message names the file, the entry and what is wrong."""


@dataclass(frozen=True)
class Planar:
    """A pose given as x, y, z and a yaw (rotation about z), in a parent frame."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0

    def pose(self):
        """The pose as ``((x, y, z), (qx, qy, qz, qw))``."""
        return (self.x, self.y, self.z), geo.quaternion_from_euler(0.0, 0.0, self.yaw)


@dataclass
class SimObject:
    """A movable object (a cube) in a container; ``pose`` in the container's frame."""

    name: str
    model: str
    pose: Planar
    color: tuple | None = None
    container: str = ""


@dataclass
class Container:
    """A container (a tray) on a workstation; ``pose`` in the workstation's frame."""

    name: str
    model: str
    pose: Planar
    safe: bool = False
    workstation: str = ""
    objects: list = field(default_factory=list)


@dataclass
class Workstation:
    """A table: ``pose`` of its top's centre in map (z = the top's height), ``approach`` where robots park."""

    name: str
    model: str
    pose: Planar
    approach: Planar
    containers: list = field(default_factory=list)


@dataclass
class Obstacle:
    """A static box known to the simulation only; ``pose`` of its centre in map."""

    name: str
    size: tuple
    pose: Planar
    color: tuple = (0.5, 0.5, 0.5, 1.0)
    enabled: bool = True


@dataclass
class RobotSpec:
    """A mobile Panda: its name (tf prefix and namespace) and its start pose on the floor in map."""

    name: str
    start: Planar


@dataclass
class World:
    """A parsed world file."""

    robots: list
    workstations: list
    obstacles: list = field(default_factory=list)
    source: str = "<string>"

    def containers(self):
        """Every container, workstation by workstation."""
        return [c for w in self.workstations for c in w.containers]

    def objects(self):
        """Every object, container by container."""
        return [o for c in self.containers() for o in c.objects]

    def find(self, name):
        """The robot, workstation, container, object or obstacle called ``name`` (None if there is none)."""
        for thing in (*self.robots, *self.workstations, *self.containers(), *self.objects(), *self.obstacles):
            if thing.name == name:
                return thing
        return None

    def pose_in_map(self, name):
        """The pose of the frame of a workstation, container or object in map, ``((x, y, z), quaternion)``.

        Raises:
            KeyError: no such workstation, container or object.
        """
        thing = self.find(name)
        if isinstance(thing, Workstation):
            return thing.pose.pose()
        if isinstance(thing, Container):
            return geo.compose(self.pose_in_map(thing.workstation), thing.pose.pose())
        if isinstance(thing, SimObject):
            return geo.compose(self.pose_in_map(thing.container), thing.pose.pose())
        if isinstance(thing, Obstacle):
            return thing.pose.pose()
        raise KeyError(f"no workstation, container, object or obstacle '{name}' in {self.source}")


# --- parsing ----------------------------------------------------------------------------------------
def load_world(path):
    """Reads and checks a world file.

    Raises:
        WorldError: the file is missing, not YAML, or describes no usable world.
    """
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as exc:
        raise WorldError(f"cannot read the world file {path}: {exc.strerror}") from exc
    return parse_world(text, path)


def parse_world(text, source="<string>"):
    """Parses and checks the YAML text of a world (see the module documentation).

    Raises:
        WorldError: what is wrong, where.
    """
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldError(f"{source} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise WorldError(f"{source}: expected a mapping with 'robots' and 'workstations'")
    _only(data, {"robots", "workstations", "obstacles"}, source)
    world = World(robots=[_robot(r, f"{source}: robots[{i}]") for i, r in enumerate(_list(data, "robots", source))],
                  workstations=[_workstation(w, f"{source}: workstations[{i}]")
                                for i, w in enumerate(_list(data, "workstations", source))],
                  obstacles=[_obstacle(o, f"{source}: obstacles[{i}]")
                             for i, o in enumerate(_list(data, "obstacles", source, required=False))],
                  source=source)
    if not world.robots:
        raise WorldError(f"{source}: no robot")
    seen = set()
    for thing in (*world.robots, *world.workstations, *world.containers(), *world.objects(), *world.obstacles):
        if thing.name in seen:
            raise WorldError(f"{source}: the name '{thing.name}' is used twice (names are tf frames: unique)")
        seen.add(thing.name)
    return world


def _only(entry, keys, where):
    unknown = sorted(set(entry) - set(keys))
    if unknown:
        raise WorldError(f"{where}: unknown key(s) {', '.join(map(str, unknown))} (allowed: {', '.join(sorted(keys))})")


def _list(entry, key, where, required=True):
    value = entry.get(key)
    if value is None:
        if required:
            raise WorldError(f"{where}: '{key}' is missing")
        return []
    if not isinstance(value, list):
        raise WorldError(f"{where}: '{key}' must be a list")
    return value


def _mapping(entry, where):
    if not isinstance(entry, dict):
        raise WorldError(f"{where}: expected a mapping, got {entry!r}")
    return entry


def _name(entry, where):
    name = entry.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise WorldError(f"{where}: 'name' must be a letter followed by letters, digits or '_' (got {name!r})")
    return name


def _number(value, what, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise WorldError(f"{where}: {what} must be a finite number (got {value!r})")
    return float(value)


def _planar(entry, key, where, z=0.0, required=True):
    value = entry.get(key)
    if value is None:
        if required:
            raise WorldError(f"{where}: '{key}' is missing")
        value = {}
    if not isinstance(value, dict):
        raise WorldError(f"{where}: '{key}' must be a mapping such as {{x: 0.0, y: 0.0, yaw: 0.0}}")
    _only(value, {"x", "y", "z", "yaw"}, f"{where}: {key}")
    numbers = {k: _number(v, f"{key}.{k}", where) for k, v in value.items()}
    numbers.setdefault("z", z)
    return Planar(**numbers)


def _color(entry, where, default=None):
    value = entry.get("color", default)
    if value is None:
        return None
    if not isinstance(value, (list, tuple)) or len(value) != 4:
        raise WorldError(f"{where}: 'color' must be [r, g, b, a] (0..1)")
    return tuple(_number(v, "color", where) for v in value)


def _model(entry, kind, where):
    try:
        return model(entry.get("model", ""), kind)
    except ValueError as exc:
        raise WorldError(f"{where}: {exc}") from exc


def _robot(entry, where):
    entry = _mapping(entry, where)
    _only(entry, {"name", "start"}, where)
    return RobotSpec(_name(entry, where), _planar(entry, "start", where, required=False))


def _workstation(entry, where):
    entry = _mapping(entry, where)
    _only(entry, {"name", "model", "pose", "approach", "containers"}, where)
    name = _name(entry, where)
    table = _model(entry, "workstation", where)
    ws = Workstation(name, table.name, _planar(entry, "pose", where, z=table.top), _planar(entry, "approach", where))
    ws.containers = [_container(c, name, f"{where}: containers[{i}]")
                     for i, c in enumerate(_list(entry, "containers", where, required=False))]
    return ws


def _container(entry, workstation, where):
    entry = _mapping(entry, where)
    _only(entry, {"name", "model", "pose", "safe", "objects"}, where)
    name = _name(entry, where)
    tray = _model(entry, "container", where)
    safe = entry.get("safe", False)
    if not isinstance(safe, bool):
        raise WorldError(f"{where}: 'safe' must be true or false")
    container = Container(name, tray.name, _planar(entry, "pose", where), safe, workstation)
    container.objects = [_object(o, name, tray.top, f"{where}: objects[{i}]")
                         for i, o in enumerate(_list(entry, "objects", where, required=False))]
    return container


def _object(entry, container, floor, where):
    entry = _mapping(entry, where)
    _only(entry, {"name", "model", "pose", "color"}, where)
    thing = _model(entry, "object", where)
    return SimObject(_name(entry, where), thing.name, _planar(entry, "pose", where, z=floor + thing.top),
                     _color(entry, where), container)


def _obstacle(entry, where):
    entry = _mapping(entry, where)
    _only(entry, {"name", "size", "pose", "color", "enabled"}, where)
    size = entry.get("size")
    if not isinstance(size, (list, tuple)) or len(size) != 3:
        raise WorldError(f"{where}: 'size' must be [x, y, z] in metres")
    size = tuple(_number(v, "size", where) for v in size)
    if min(size) <= 0.0:
        raise WorldError(f"{where}: 'size' must be positive")
    enabled = entry.get("enabled", True)
    if not isinstance(enabled, bool):
        raise WorldError(f"{where}: 'enabled' must be true or false")
    return Obstacle(_name(entry, where), size, _planar(entry, "pose", where), _color(entry, where, (0.5, 0.5, 0.5, 1)),
                    enabled)
