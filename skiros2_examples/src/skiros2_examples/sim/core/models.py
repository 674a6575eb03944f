"""The object models a world file may name (``model: tray``): which pybullet_data URDF, at what scale, and the
measures the world needs to stack things (the height of a table top, the floor of a tray).

Every model's frame is where things stand on it: a workstation's frame is the centre of its table top, a
container's frame the centre of its base, an object's frame its centre.
"""

from dataclasses import dataclass

__all__ = ["MODELS", "Model", "model"]


@dataclass(frozen=True)
class Model:
    """An object model.

    Attributes:
        name: the name world files use.
        kind: ``workstation``, ``container``, ``object`` or ``obstacle`` (where it may appear in a world file).
        urdf: the file in pybullet_data (``""``: a box made from ``size``).
        scale: pybullet's ``globalScaling``.
        size: bounding box (x, y, z) in metres, at that scale.
        top: height of the surface things stand on, above the model's URDF origin (table top, tray floor).
        mass: kg (0: static), for generated boxes.
    """

    name: str
    kind: str
    urdf: str
    scale: float
    size: tuple
    top: float
    mass: float = 0.0


MODELS = {m.name: m for m in (
    Model("table", "workstation", "table/table.urdf", 1.0, (1.5, 1.0, 0.625), 0.625),
    Model("tray", "container", "tray/traybox.urdf", 0.4, (0.24, 0.24, 0.05), 0.006),
    Model("cube", "object", "cube_small.urdf", 1.0, (0.05, 0.05, 0.05), 0.025, 0.1),
    Model("box", "obstacle", "", 1.0, (0.1, 0.1, 0.1), 0.05),
)}
"""Every model, by name."""


def model(name, kind):
    """The model ``name``, which must be of ``kind``.

    Raises:
        ValueError: unknown model, or one of another kind (the message lists the right ones).
    """
    found = MODELS.get(name)
    if found is None or found.kind != kind:
        names = ", ".join(m.name for m in MODELS.values() if m.kind == kind)
        raise ValueError(f"unknown {kind} model '{name}' (known: {names})")
    return found
