"""The skills of a skill manager: libraries loaded, implementations created and registered in the world model
(reference §5.2).

Each implementation added is one element of its skill type (label = implementation name) with its parameter and
condition elements, linked to the robot by ``skiros:hasSkill``; its type gets the class chain
``skiros:Skill > skiros:<Package> > skiros:<Module> > <type>`` in the ontology when it has no class yet (e.g.
``skiros:Skill > skiros:Skiros2StdSkills > skiros:UtilityPrimitives > skiros:Wait``). Clients see a skill as its
:class:`~skiros2_skill.core.skill_holder.SkillHolder`.
"""

from __future__ import annotations

import skiros2_common.tools.logger as log
from skiros2_common.core.utils import camelize, with_prefix
from skiros2_common.core.vocabulary import HAS_SKILL
from skiros2_common.core.world_element import SELF
from skiros2_world_model.core.errors import WorldModelError

from .robot_registration import remove_element
from .skill_holder import SkillHolder, copy_params

__all__ = ["SkillLoadError", "SkillRegistry"]

_TAG = "SkillManager"


class SkillLoadError(Exception):
    """A skill library or a skill cannot be loaded; the message names it and says what to check."""


class SkillRegistry:
    """The loaded skills of one manager and their elements in the world model.

    Args:
        wmi: the world model interface.
        instanciator: the manager's SkillInstanciator (libraries and instances).
        manager_name: the manager's name (``/test_robot``), the ``manager`` of every SkillHolder.
        robot_id: the id of the manager's robot element (``robot skiros:hasSkill skill``).
        verbose: log each loaded library and skill.
    """

    def __init__(self, wmi, instanciator, manager_name, robot_id, verbose=True):
        self._wmi = wmi
        self._instanciator = instanciator
        self._manager_name = manager_name
        self._robot_id = robot_id
        self._verbose = verbose
        self._skills = {}  # implementation label -> SkillHolder
        self._skill_elements = {}  # implementation label -> element id
        self._known_classes = set()

    @property
    def skills(self):
        """Implementation label -> SkillHolder of every loaded skill (the dict itself: do not change it)."""
        return self._skills

    @property
    def skill_elements(self):
        """Implementation label -> id of its skill element in the world model (the dict itself)."""
        return self._skill_elements

    def get(self, name):
        """The SkillHolder of an implementation label, or None."""
        return self._skills.get(name)

    # --- libraries and skills -------------------------------------------------------------------
    def load_library(self, package):
        """Loads a skill library (a Python package). Returns the names of the classes found.

        Raises:
            SkillLoadError: the package cannot be imported.
        """
        try:
            classes = self._instanciator.load_library(package)
        except ImportError as exc:
            raise SkillLoadError(f"Cannot load the skill library '{package}': {exc}. Check that the package is "
                                 "built (catkin) and on the PYTHONPATH of the skill manager (source the "
                                 "workspace's setup file), and that the name in libraries_list is its Python "
                                 "package name.") from None
        except Exception as exc:  # noqa: BLE001 - the library's own module code ran: any failure is the library's
            raise SkillLoadError(f"Cannot load the skill library '{package}': {type(exc).__name__}: {exc}") from None
        names = [c.__name__ for c in classes]
        if self._verbose:
            log.info(_TAG, f"Loaded library {package}: {', '.join(names) or 'no skill classes'}")
        if not classes:
            log.warn(_TAG, f"The library '{package}' has no skill classes (SkillDescription, PrimitiveBase, SkillBase "
                           "subclasses without subclasses)")
        return names

    def add_skill(self, name):
        """Creates the implementation ``name``, registers it in the world model and returns its SkillHolder.

        Returns None (with a warning) when its ``onInit`` refused to load.

        Raises:
            SkillLoadError: no loaded library has that implementation, or it fails to initialise.
        """
        if name in self._skills:
            return self._skills[name]
        try:
            instance = self._instanciator.add_instance(name)
        except KeyError as exc:
            text = exc.args[0] if exc.args else str(exc)
            raise SkillLoadError(f"Cannot add the skill '{name}': {text}. Check skill_list (implementation class "
                                 "names, e.g. 'wait') and libraries_list (the packages that define them).") from None
        except Exception as exc:  # noqa: BLE001 - the skill's own code ran (its description, onInit)
            raise SkillLoadError(f"Cannot add the skill '{name}': its initialisation raised "
                                 f"{type(exc).__name__}: {exc}") from None
        if instance is None:
            log.warn(_TAG, f"The skill '{name}' refused to load (onInit returned False)")
            return None
        self._define_class(instance)
        element = instance.toElement()
        element.addRelation(self._robot_id, HAS_SKILL, SELF)
        try:
            self._wmi.add_element(element)
        except WorldModelError as exc:
            raise SkillLoadError(f"Cannot register the skill '{name}' in the world model: {exc}") from None
        self._skill_elements[instance.label] = element.id
        holder = SkillHolder(self._manager_name, instance.type, instance.label, copy_params(instance.params))
        self._skills[instance.label] = holder
        if self._verbose:
            log.info(_TAG, f"Added skill {instance.type}:{instance.label} ({element.id})")
        return holder

    def remove_all(self):
        """Removes every skill element of this manager from the world model (at shutdown).

        Returns:
            bool: False when the world model is not reachable (the remaining elements stay registered, until this
            manager starts again). The registry forgets them either way.
        """
        reached = True
        for label, eid in list(self._skill_elements.items()):
            if not remove_element(self._wmi, eid, f"skill {label}"):
                reached = False
                break
        self._skill_elements.clear()
        return reached

    # --- the class chain ------------------------------------------------------------------------
    def _define_class(self, instance):
        """Adds ``skiros:Skill > skiros:<Package> > skiros:<Module> > <type>`` to the ontology when missing."""
        stype = instance.type
        if stype in self._known_classes:
            return
        wmi = self._wmi
        if not self._has_parent_class(stype):
            description = instance.description
            module = type(description if description is not None else instance).__module__
            parent = "skiros:Skill"
            for part in module.split("."):
                cls = with_prefix(camelize(part))
                if cls not in self._known_classes:
                    if not self._has_parent_class(cls):
                        wmi.add_class(cls, parent)
                    self._known_classes.add(cls)
                parent = cls
            wmi.add_class(stype, parent)
        self._known_classes.add(stype)

    def _has_parent_class(self, cls):
        """True if the ontology has ``cls rdfs:subClassOf`` something (one cheap query)."""
        query = getattr(self._wmi, "query_ontology", None)
        if query is None or not hasattr(self._wmi, "add_prefix"):
            return self._wmi.get_super_class(cls) is not None
        term = self._wmi.add_prefix(cls)
        return bool(query(f"SELECT ?x WHERE {{ {term} rdfs:subClassOf ?x . FILTER(?x != {term}) }} LIMIT 1"))
