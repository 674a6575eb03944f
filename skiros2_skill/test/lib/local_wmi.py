"""The skill engine tests' in-process world model: :class:`skiros2_world_model.core.local_world_model_interface.
LocalWorldModelInterface` (the real world model service and the ROS client's logic, no master), plus what the
tests use to look inside: ``calls`` (how often the engine asked for what), ``add`` and ``set_property`` (a scene
in one line, a change "by another client"), and ``wm`` (the scene store).
"""

import os

from skiros2_common.core.world_element import SELF, Element
from skiros2_world_model.core import local_world_model_interface as lwmi

_HERE = os.path.dirname(os.path.abspath(__file__))
OWL_DIR = lwmi.base_ontology_dir()

_COUNTED = ("get_element", "add_element", "update_element", "update_element_properties", "remove_element",
            "resolve_elements", "set_relation", "get_relations", "check_relation", "query_ontology")


class LocalWorldModelInterface(lwmi.LocalWorldModelInterface):
    """A fresh world model (its own service: scenes of two interfaces never meet) and its interface.

    Attributes:
        calls: counts of the calls per method (tests check what the engine asks the world model).
    """

    def __init__(self, context_id=None, service=None, make_cache=False):
        super().__init__("engine_tests", service, make_cache=make_cache)
        self.calls = {}
        self.wm = self.service.wm
        self.ontology = self.service.ontology

    def _count_call(self, name):
        self.calls[name] = self.calls.get(name, 0) + 1

    def add(self, etype, label="", properties=None, relations=()):
        """Adds an element under the scene root: ``properties`` {key: value}, ``relations`` [(pred, other_id)]
        from the new element. Returns the stored element."""
        e = Element(etype, label)
        for k, v in (properties or {}).items():
            e.setProperty(k, v)
        e.addRelation("skiros:Scene-0", "skiros:contain", SELF)
        for pred, other in relations:
            e.addRelation(SELF, pred, other)
        return self.add_element(e)

    def set_property(self, eid, key, value):
        """Changes one property of a stored element (as another client would)."""
        e = self.get_element(eid)
        e.setProperty(key, value)
        self.update_element_properties(e)


def _counting(name):
    method = getattr(lwmi.LocalWorldModelInterface, name)

    def counted(self, *args, **kwargs):
        self._count_call(name)
        return method(self, *args, **kwargs)

    counted.__name__ = name
    counted.__doc__ = method.__doc__
    return counted


for _name in _COUNTED:
    setattr(LocalWorldModelInterface, _name, _counting(_name))
