"""An in-process world model interface for the skill engine's tests and benchmark.

``LocalWorldModelInterface`` exposes the methods of ``skiros2_world_model.ros.world_model_interface.
WorldModelInterface`` that the engine, the conditions and the test skills call, answered by the real world model
core (``skiros2_world_model.core.world_model.WorldModel`` on ``core.ontology.Ontology`` loaded with the project's
ontologies) instead of the ROS services. No rospy, no master.
"""

import os

from skiros2_common.core.world_element import SELF, Element
from skiros2_world_model.core.ontology import Ontology
from skiros2_world_model.core.world_model import WorldModel, WorldModelError
from skiros2_world_model.core.world_model_abstract_interface import WmException

_HERE = os.path.dirname(os.path.abspath(__file__))
OWL_DIR = os.path.normpath(os.path.join(_HERE, "..", "..", "..", "skiros2", "skiros2", "owl"))

_ONTOLOGY = None


def shared_ontology():
    """The project's ontologies, loaded once per process (the world models of the tests share it)."""
    global _ONTOLOGY
    if _ONTOLOGY is None:
        _ONTOLOGY = Ontology()
        _ONTOLOGY.load_directory(OWL_DIR)
    return _ONTOLOGY


def _is_id(x):
    return isinstance(x, str) and "-" in x[1:]


class LocalWorldModelInterface:
    """The world model interface of a skill, answered in-process by a WorldModel scene.

    Args:
        context_id: the scene's named graph (a fresh one per interface, so tests do not see each other's scenes).

    Attributes:
        calls: counts of the calls per method (tests check what the engine asks the world model).
    """

    _count = 0

    def __init__(self, context_id=None):
        LocalWorldModelInterface._count += 1
        self.ontology = shared_ontology()
        self.wm = WorldModel(self.ontology, context_id or f"scene{LocalWorldModelInterface._count}")
        self.wm.reset()
        self.calls = {}

    def _count_call(self, name):
        self.calls[name] = self.calls.get(name, 0) + 1

    # --- elements -------------------------------------------------------------------------------
    def get_element(self, eid, context_id="scene"):
        self._count_call("get_element")
        try:
            return self.wm.get_element(eid)
        except WorldModelError as e:
            raise WmException(str(e)) from None

    def add_element(self, e, context_id="scene"):
        self._count_call("add_element")
        stored = self.wm.add_element(e)
        e._id = stored.id
        e._properties = stored._properties
        e._relations = stored._relations
        return e

    def add_elements(self, es, context_id="scene"):
        return [self.add_element(e) for e in es]

    def update_element(self, e, context_id="scene"):
        self._count_call("update_element")
        try:
            self.wm.update_element(e)
        except WorldModelError:
            return -1
        return e.id

    def update_element_properties(self, e, reasoner="", context_id="scene"):
        self._count_call("update_element_properties")
        try:
            self.wm.update_properties(e)
        except WorldModelError:
            return -1
        return e.id

    def remove_element(self, e, recursive=True, rel_filter="skiros:sceneProperty", type_filter="", context_id="scene"):
        self._count_call("remove_element")
        eid = e.id if isinstance(e, Element) else e
        try:
            if recursive:
                self.wm.remove_recursive(eid, rel_filter=rel_filter, type_filter=type_filter)
            else:
                self.wm.remove_element(eid)
        except WorldModelError:
            return -1
        if isinstance(e, Element):
            e._id = ""
        return 1

    def resolve_elements(self, template, context_id="scene"):
        self._count_call("resolve_elements")
        probe = Element(template.type, template.label)
        probe._properties = template._properties
        return self.wm.resolve_elements(probe)

    def resolve_element(self, template, context_id="scene"):
        found = self.resolve_elements(template)
        return found[0] if found else None

    def get_template_element(self, name):
        return self.wm.get_template_element(name)

    def get_scene(self):
        return self.wm.get_recursive("skiros:Scene-0"), ""

    # --- relations ------------------------------------------------------------------------------
    def set_relation(self, subj, pred, obj, value=True):
        self._count_call("set_relation")
        self.wm.set_relation(subj, pred, obj, value)
        return True

    def get_relations(self, subj, pred, obj):
        self._count_call("get_relations")
        if subj == SELF or obj == SELF:
            return []
        return self.wm.get_relations(subj, pred, obj)

    def check_relation(self, subj, pred, obj, state, abstract):
        self._count_call("check_relation")
        if abstract:
            return state is False
        sid = subj.id if subj.getIdNumber() >= 0 else ""
        oid = obj.id if obj.getIdNumber() >= 0 else ""
        return bool(self.get_relations(sid, pred, oid)) == state

    # --- ontology -------------------------------------------------------------------------------
    def get_sub_classes(self, cls, recursive=True):
        return self.ontology.sub_classes(cls, recursive)

    def get_sub_properties(self, prop, recursive=True):
        return self.ontology.sub_properties(prop, recursive)

    def query_ontology(self, query, cut_prefix=True, context=""):
        self._count_call("query_ontology")
        return self.ontology.query(query, context, cut_prefix)

    # --- helpers for tests ----------------------------------------------------------------------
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
        e = self.wm.get_element(eid)
        e.setProperty(key, value)
        self.wm.update_properties(e)
