"""The robot of a skill manager in the world model (reference §5.1).

:func:`register_robot` finds the robot element by label (a manager that starts again takes its robot back and
removes the skill elements an earlier run left), or instanciates it from the template individual of that name
with its devices, in the scene; a robot without template is added as a bare ``cora:Robot``. Its
``skiros:SkillMgr`` becomes the manager's name, the key discovery uses.
"""

from __future__ import annotations

import skiros2_common.tools.logger as log
from skiros2_common.core.vocabulary import CONTAIN, HAS_SKILL, SCENE_ROOT, SKILL_MGR
from skiros2_common.core.world_element import SELF, Element
from skiros2_world_model.core.errors import WorldModelError

__all__ = ["register_robot", "remove_element"]

_TAG = "SkillManager"


def remove_element(wmi, eid, what):
    """Removes an element and what it reaches over sceneProperty (``what`` names it in the log).

    Returns:
        bool: False when the world model is unreachable (True when it is gone, also when it was gone already).
    """
    try:
        wmi.remove_element(eid, recursive=True)
    except WorldModelError as exc:  # already gone (the server answered: server_message), or no server
        log.debug(_TAG, f"removing {what}: {exc}")
        return getattr(exc, "server_message", None) is not None
    return True


def _instanciate_robot(wmi, name):
    """The robot from the template individual ``name`` (devices included) and its start location, in the scene;
    a bare ``cora:Robot`` when there is no such template."""
    template = None
    try:
        template = wmi.get_template_element(name)
    except WorldModelError as exc:  # no template individual of that name
        log.debug(_TAG, f"no template {name}: {exc}")
    in_scene = [{"src": SCENE_ROOT, "type": CONTAIN, "dst": SELF}]
    if template is not None:
        robot = wmi.instanciate(name, recursive=True, relations=in_scene)
        starts = template.getRelations(subj=SELF, pred="skiros:hasStartLocation")
        if starts:
            location = wmi.instanciate(starts[0]["dst"], False, in_scene)
            wmi.set_relation(robot.id, "skiros:at", location.id)
        log.info(_TAG, f"Instanciated robot {robot.id} from the template {name}")
        return robot
    log.warn(_TAG, f"No robot {name} in the world model and no template individual {name} in the "
                   "ontology: adding a bare cora:Robot. Give it devices in a robot description file "
                   "(an owl:NamedIndividual of type cora:Robot in the world model's workspace_dir).")
    robot = Element("cora:Robot", name)
    robot.addRelation(SCENE_ROOT, CONTAIN, SELF)
    wmi.add_element(robot)
    return robot


def register_robot(wmi, name, manager_name):
    """Finds the robot element labelled ``name`` or instanciates it, and names ``manager_name`` its skill manager.

    Args:
        wmi: the world model interface.
        name: the robot's full name, e.g. ``skiros:test_robot`` (its label, and the template individual).
        manager_name: the skill manager's name (e.g. ``/test_robot``), written to ``skiros:SkillMgr``.

    Returns:
        Element: the robot element as the world model holds it.

    Raises:
        WmException: the world model is not reachable, or refused the robot.
    """
    robot = wmi.resolve_element(Element("cora:Robot", name))
    if robot is not None:
        log.info(_TAG, f"Found robot {robot.id} ({name}) in the world model: reusing it")
        for r in robot.getRelations(subj=SELF, pred=HAS_SKILL):
            remove_element(wmi, r["dst"], f"skill {r['dst']} left by a previous run")
    else:
        robot = _instanciate_robot(wmi, name)
    robot = wmi.get_element(robot.id)
    robot.setProperty(SKILL_MGR, manager_name)
    wmi.update_element_properties(robot)
    robot = wmi.get_element(robot.id)
    log.info(_TAG, f"Registered robot {robot.id} ({name}), skiros:SkillMgr {manager_name}")
    return robot
