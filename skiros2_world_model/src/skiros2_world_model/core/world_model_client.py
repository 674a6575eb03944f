"""The transport-independent part of the world model client: elements, relations, templates, grounding.

:class:`WorldModelClient` holds the logic of the original's ``WorldModelInterface`` (adding elements with their
local relations, instanciating templates, relations through reasoners and sub-properties, grounding) on top of four
transport callables (``request -> response``, raising :class:`WmException` with the server's message when it
answered): ``_get_srv``, ``_modify_srv``, ``_set_relation_srv``, ``_query_relations_srv`` (and those of
:class:`~skiros2_world_model.core.ontology_client.OntologyClient`). The ROS transport, with the monitor-coherent
cache, is ``skiros2_world_model.ros.world_model_interface.WorldModelInterface``; the in-process one is
:class:`~skiros2_world_model.core.local_world_model_interface.LocalWorldModelInterface`. Both therefore behave the
same; the contract tests (``test/contract``) check it.
"""

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
import skiros2_msgs.srv as srvs
from skiros2_common.core import grounding, world_element
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.vocabulary import CONTAIN, HAS_A, SCENE_PROPERTY, SCENE_ROOT
from skiros2_common.core.world_element import SELF, Element

from .ontology_client import OntologyClient, register_own_file
from .scene_cache import _relation_triples, clone_element
from .world_model_abstract_interface import WmException, WorldModelAbstractInterface

__all__ = ["Element", "WmException", "WorldModelClient"]

register_own_file(__file__)

DEFAULT_INSTANCIATE_FILTER = (HAS_A, CONTAIN)


def _is_id(x):
    return isinstance(x, str) and x.find("-") > 0


class WorldModelClient(OntologyClient, WorldModelAbstractInterface):
    """Client of the world model scene and its ontology, whatever the transport (see the module doc)."""

    Element = Element

    @property
    def _shared_cache(self):
        """The cache that changes made here invalidate (None: no cache)."""
        return None

    def get_scene_name(self):
        """The scene file the world model was started with, or ""."""
        return ""

    # --- plumbing -------------------------------------------------------------------------------
    def _store(self, elements, snapshot_id):
        cache = self._shared_cache
        return cache is not None and cache.store(elements, snapshot_id)

    def _invalidate(self, ids):
        cache = self._shared_cache
        if cache is not None:
            cache.invalidate(ids)

    def _relation_ends(self, e):
        ends = {e.id}
        for r in e.getRelations():
            for end in (r["src"], r["dst"]):
                if _is_id(end):
                    ends.add(end)
        cache = self._shared_cache
        if cache is not None:
            with cache._lock:
                old = cache._elements.get(e.id)
                if old is not None:
                    for s, _p, o in _relation_triples(old, e.id):
                        ends.update((s, o))
        return ends

    def _get(self, action, element=None, context="scene", relation_filter="", type_filter=""):
        req = srvs.WmGetRequest(action=action, context=context, element=element or msgs.WmElement(),
                                relation_filter=relation_filter, type_filter=type_filter)
        return self._get_srv(req)

    def _modify(self, action, elements, context="scene", relation_filter="", type_filter=""):
        req = srvs.WmModifyRequest(author=self._author(), action=action, context=context, elements=elements,
                                   relation_filter=relation_filter, type_filter=type_filter)
        return self._modify_srv(req)

    # --- monitor --------------------------------------------------------------------------------
    # --- scene ----------------------------------------------------------------------------------
    def get_scene(self):
        """The whole scene: ``(elements, snapshot_id)``, elements reachable from skiros:Scene-0 over sceneProperty."""
        res = self._get(srvs.WmGetRequest.GET_RECURSIVE, msgs.WmElement(id=SCENE_ROOT), relation_filter=SCENE_PROPERTY)
        elements = [utils.msg2element(m) for m in res.elements]
        self._store(res.elements, res.snapshot_id)
        return elements, res.snapshot_id

    def is_scene_element(self, eid):
        """True if ``eid`` has the form of a scene id (``<type>-<n>``)."""
        return _is_id(eid)

    # --- reading elements -----------------------------------------------------------------------
    def get_element(self, eid, context_id="scene"):
        """The element ``eid`` (from the cache when there is one and it holds it).

        Raises:
            WmException: no such element (the server's message says so).
        """
        if self._cache is not None and context_id == "scene":
            e = self._cache.get(eid)
            if e is not None:
                return e
        res = self._get(srvs.WmGetRequest.GET, msgs.WmElement(id=eid), context_id)
        if not res.elements:
            raise WmException(f"{self._get_srv.resolved_name}: no element '{eid}' in context '{context_id}'",
                              service=self._get_srv.resolved_name)
        e = utils.msg2element(res.elements[0])
        if context_id == "scene" and self._store([e], res.snapshot_id):
            return clone_element(e)
        return e

    def get_template_element(self, uri):
        """The template individual ``uri`` of the ontology as an element (label and skiros:Template = ``uri``).

        Raises:
            WmException: no such individual.
        """
        res = self._get(srvs.WmGetRequest.GET_TEMPLATE, msgs.WmElement(label=uri))
        if not res.elements:
            raise WmException(f"{self._get_srv.resolved_name}: no template individual '{uri}'",
                              service=self._get_srv.resolved_name)
        return utils.msg2element(res.elements[0])

    def get_branch(self, eid, relation_filter=SCENE_PROPERTY, type_filter=""):
        """``eid`` (first) and the elements reachable from it over ``relation_filter`` (and sub-properties)
        whose type is ``type_filter`` or a subclass ("" = any)."""
        res = self._get(srvs.WmGetRequest.GET_RECURSIVE, msgs.WmElement(id=eid), relation_filter=relation_filter,
                        type_filter=type_filter)
        self._store(res.elements, res.snapshot_id)
        return [utils.msg2element(m) for m in res.elements]

    def resolve_elements(self, template, context_id="scene"):
        """The elements matching a template: type (or a subclass), label (unless ""/"Unknown"), property values
        (a value "" only asks for the key). Relation placeholders of the template are not sent."""
        probe = Element(template.type, template.label, "")
        probe._properties = template._properties
        probe._relations = [r for r in template.getRelations()
                            if r.get("state", True) and not r.get("abstract", False)
                            and (r["src"] == SELF or _is_id(r["src"])) and (r["dst"] == SELF or _is_id(r["dst"]))]
        res = self._get(srvs.WmGetRequest.RESOLVE, utils.element2msg(probe), context_id)
        if context_id == "scene":
            self._store(res.elements, res.snapshot_id)
        return [utils.msg2element(m) for m in res.elements]

    def resolve_element(self, template, context_id="scene"):
        """The first element matching the template, or None."""
        found = self.resolve_elements(template, context_id)
        return found[0] if found else None

    # --- writing elements -----------------------------------------------------------------------
    @staticmethod
    def _write_back(e, m):
        stored = utils.msg2element(m)
        e._id = stored.id
        e._properties = stored._properties
        e._relations = stored._relations

    def add_elements(self, es, context_id="scene"):
        """Adds elements; their ids (and the stored properties and relations) are written into the objects,
        then their local relations (to Element objects not yet in the world model) are resolved.

        Returns:
            list[Element]: ``es``.

        Raises:
            WmException: the server rejected an element.
        """
        es = list(es)
        if not es:
            return es
        res = self._modify(srvs.WmModifyRequest.ADD, [utils.element2msg(e) for e in es], context_id)
        if len(res.elements) != len(es):
            raise WmException(f"{self._modify_srv.resolved_name}: added {len(es)} elements, the server returned "
                              f"{len(res.elements)}", service=self._modify_srv.resolved_name)
        for e, m in zip(es, res.elements, strict=True):
            self._write_back(e, m)
        if context_id == "scene":
            self._invalidate(set().union(*(self._relation_ends(e) for e in es)))
        for e in es:
            self._resolve_local_relations(e, context_id)
        return es

    def add_element(self, e, context_id="scene"):
        """Adds an element: its id is written into it, then its local relations are resolved (the related
        Element objects are added, or updated, with the relation back to it).

        Returns:
            Element: ``e``, now with its id.

        Raises:
            WmException: the server rejected the element.
        """
        return self.add_elements([e], context_id)[0]

    def _resolve_local_relations(self, e, context_id="scene"):
        pending, e._local_relations = e._local_relations, []
        for r in pending:
            src, pred, dst = r["src"], r["type"], r["dst"]
            state, abstract = r.get("state", True), r.get("abstract", False)
            if isinstance(dst, Element) and not isinstance(src, Element) and src in (SELF, e.id):
                other, outgoing = dst, True
            elif isinstance(src, Element) and not isinstance(dst, Element) and dst in (SELF, e.id):
                other, outgoing = src, False
            else:
                log.error("WorldModelInterface", f"{e.printState()}: local relation {src}-{pred}-{dst} does not "
                          "involve the element itself; ignored")
                continue
            if other.id:
                if outgoing:
                    self.set_relation(e.id, pred, other.id, state)
                    other.addRelation(e.id, pred, SELF, state, abstract)
                else:
                    self.set_relation(other.id, pred, e.id, state)
                    other.addRelation(SELF, pred, e.id, state, abstract)
            else:
                if outgoing:
                    other.addRelation(e.id, pred, SELF, state, abstract)
                else:
                    other.addRelation(SELF, pred, e.id, state, abstract)
                self.add_element(other, context_id)
            if outgoing:
                e.addRelation(SELF, pred, other.id, state, abstract)
            else:
                e.addRelation(other.id, pred, SELF, state, abstract)

    def update_element(self, e, context_id="scene"):
        """Replaces the stored element by ``e`` (properties and relations), then resolves its local relations.

        Returns:
            str | int: the element's id, or -1 if ``e`` has no id (nothing sent).

        Raises:
            WmException: the server rejected the update (e.g. unknown id).
        """
        if not e.id:
            log.error("update_element", f"{e.printState()} has no id: add it first")
            return -1
        ends = self._relation_ends(e) if context_id == "scene" else ()
        res = self._modify(srvs.WmModifyRequest.UPDATE, [utils.element2msg(e)], context_id)
        if res.elements and res.elements[0].id == e.id:
            self._write_back(e, res.elements[0])
        self._invalidate(ends)
        self._resolve_local_relations(e, context_id)
        return e.id

    def update_element_properties(self, e, reasoner="", context_id="scene"):
        """Replaces the stored properties (and label) by ``e``'s; only ``reasoner``'s properties if given.

        Returns:
            str | int: the element's id, or -1 if ``e`` has no id.

        Raises:
            WmException: the server rejected the update.
        """
        if not e.id:
            log.error("update_element_properties", f"{e.printState()} has no id: add it first")
            return -1
        self._modify(srvs.WmModifyRequest.UPDATE_PROPERTIES, [utils.element2msg(e)], context_id, type_filter=reasoner)
        if context_id == "scene":
            self._invalidate([e.id])
        return e.id

    def remove_element(self, e, recursive=True, rel_filter=SCENE_PROPERTY, type_filter="", context_id="scene"):
        """Removes an element (an Element or an id); with ``recursive``, also what it reaches over ``rel_filter``
        (and sub-properties) whose type is ``type_filter`` or a subclass. Clears the id of a passed Element.

        Returns:
            int: 1, or -1 if there is no id (nothing sent).

        Raises:
            WmException: the server rejected the removal (e.g. unknown id).
        """
        obj = e if isinstance(e, Element) else None
        eid = e.id if obj is not None else e
        if not eid:
            log.error("remove_element", "the element has no id: nothing to remove")
            return -1
        msg = utils.element2msg(obj) if obj is not None else msgs.WmElement(id=eid)
        affected = set()
        cache = self._shared_cache
        if cache is not None and context_id == "scene":
            affected = {eid}
            cached = cache._elements.get(eid)
            if cached is not None:
                for s, _p, o in _relation_triples(cached, eid):
                    affected.update((s, o))
            if recursive:
                affected |= cache.descendants(eid, set(self.get_sub_properties(rel_filter)) if rel_filter else None)
        action = srvs.WmModifyRequest.REMOVE_RECURSIVE if recursive else srvs.WmModifyRequest.REMOVE
        self._modify(action, [msg], context_id, relation_filter=rel_filter, type_filter=type_filter)
        self._invalidate(affected)
        if obj is not None:
            obj._id = ""
        return 1

    # --- templates ------------------------------------------------------------------------------
    def instanciate(self, template, recursive=False, relations=None, relation_filter=None, antiloop_bind=None):
        """Adds an instance of a template individual of the ontology.

        Args:
            template: the template's name (e.g. ``"skiros:test_robot"``) or a template Element.
            recursive: also instanciate the templates it points to over ``relation_filter``, each linked to
                its parent by the same relation.
            relations: the relations of the new element, replacing the template's (e.g.
                ``[{"src": "skiros:Scene-0", "type": "skiros:contain", "dst": "-1"}]``).
            relation_filter: relations followed when recursive (default skiros:hasA and skiros:contain).
            antiloop_bind: template names not to instanciate (again); filled as templates are instanciated.

        Returns:
            Element: the added element.

        Raises:
            WmException: unknown template, or the server rejected an element.
        """
        relation_filter = list(DEFAULT_INSTANCIATE_FILTER if relation_filter is None else relation_filter)
        bound = set() if antiloop_bind is None else antiloop_bind
        if isinstance(template, str):
            name = template
            element = self.get_template_element(template)
        else:
            element = template
            name = element.getProperty("skiros:Template").value if element.hasProperty("skiros:Template",
                                                                                      not_none=True) else element.label
        bound.add(name)
        children = [r for r in element.getRelations(subj=SELF, pred=relation_filter) if isinstance(r["dst"], str)]
        element._id = ""
        element._relations = []
        for r in relations or []:
            element.addRelation(r["src"], r["type"], r["dst"], r.get("state", True), r.get("abstract", False))
        self.add_element(element)
        if recursive:
            for r in children:
                if r["dst"] in bound:
                    continue
                self.instanciate(r["dst"], True, [{"src": element.id, "type": r["type"], "dst": SELF}],
                                 relation_filter, bound)
        return element

    # --- relations ------------------------------------------------------------------------------
    def set_relation(self, subj, pred, obj, value=True):
        """Adds (value True) or removes (False) the relation ``subj pred obj`` between scene elements.

        Returns:
            bool: the server's ok.

        Raises:
            WmException: the server rejected it (unknown element or predicate).
        """
        req = srvs.WmSetRelationRequest(author=self._author(), relation=utils.makeRelationMsg(subj, pred, obj),
                                        value=value)
        res = self._set_relation_srv(req)
        self._invalidate([subj, obj])
        return res.ok

    def get_reasoner(self, name):
        """The reasoner plugin (loaded in this process from ``wm/reasoners_pkgs``) called ``name``, or the one
        owning the relation, property or data code ``name``.

        Raises:
            KeyError: no loaded reasoner matches.
        """
        registry = world_element.reasoners
        registry.ensure_loaded()
        if name in registry.by_name:
            return registry.by_name[name]
        owner = registry.by_relation.get(name) or registry.by_data_code.get(name) or registry.by_property.get(name)
        if owner is None:
            raise KeyError(f"No loaded reasoner is or owns '{name}' (loaded: {sorted(registry.by_name)})")
        return registry.get(owner)

    def _reasoner_of_relation(self, pred):
        registry = world_element.reasoners
        registry.ensure_loaded()
        owner = registry.by_relation.get(pred)
        return registry.by_name.get(owner) if owner else None

    def get_reasoner_relations(self, subj, pred, obj):
        """``[{'src', 'type', 'dst'}]`` if the reasoner owning ``pred`` computes it between the two, else [].

        ``subj``/``obj`` are ids or Elements.
        """
        reasoner = self.get_reasoner(pred)
        s = subj if isinstance(subj, Element) else self.get_element(subj)
        o = obj if isinstance(obj, Element) else self.get_element(obj)
        if pred in reasoner.computeRelations(s, o):
            return [utils.makeRelation(s.id, pred, o.id)]
        return []

    def get_relations(self, subj, pred, obj):
        """The relations ``subj pred obj`` in the scene, ``pred`` including its sub-properties.

        With all three given (ids, not ""/"-1"): a predicate owned by a reasoner is computed by it; otherwise
        the subject element's relations are checked (from the cache when there is one). Else the
        ``scene/query_relations`` service answers ("" is a wildcard, "-1" is not).

        Returns:
            list[dict]: ``{'src', 'type', 'dst'}`` per relation found (``type`` the actual predicate).
        """
        return self._get_relations(subj, pred, obj, None)

    def _get_relations(self, subj, pred, obj, known):
        if subj and obj and pred and subj != SELF and obj != SELF:
            reasoner = self._reasoner_of_relation(pred)
            if reasoner is not None:
                s = self._known_element(subj, known)
                o = self._known_element(obj, known)
                return [utils.makeRelation(subj, pred, obj)] if pred in reasoner.computeRelations(s, o) else []
            preds = set(self.get_sub_properties(pred))
            found = []
            for r in self._known_element(subj, known).getRelations():
                if r["type"] in preds and r["src"] in (SELF, subj) and r["dst"] == obj:
                    rel = utils.makeRelation(subj, r["type"], obj)
                    if rel not in found:
                        found.append(rel)
            return found
        res = self._query_relations_srv(srvs.WmQueryRelationsRequest(relation=utils.makeRelationMsg(subj, pred, obj)))
        return [utils.msg2relation(m) for m in res.matches]

    def _known_element(self, eid, known):
        if known is not None:
            e = known.get(eid)
            if e is None:
                e = known[eid] = self.get_element(eid)
            return e
        return self.get_element(eid)

    @staticmethod
    def _template_name(e):
        if e.hasProperty("skiros:Template", not_none=True):
            return e.getProperty("skiros:Template").value
        if ":" in e.label:
            return e.label
        return None

    def check_relation(self, subj, pred, obj, state, abstract, _known=None):
        """True if the relation ``subj pred obj`` (Elements) is as ``state`` wants it.

        Concrete (``abstract`` False): ``bool(get_relations(subj.id, pred, obj.id)) == state`` (an element without
        id is a wildcard). Abstract: the object's template is among the objects of ``pred`` of the subject's
        template in the ontology (templates from ``skiros:Template``, else a ``prefix:name`` label).
        """
        if abstract:
            s, o = self._template_name(subj), self._template_name(obj)
            if s is None or o is None:
                return state is False
            objects = {row.split(" ", 2)[2] for row in self.get_triples(s, pred) if row.count(" ") >= 2}
            return (o in objects) == state
        sid = subj.id if subj.getIdNumber() >= 0 else ""
        oid = obj.id if obj.getIdNumber() >= 0 else ""
        return bool(self._get_relations(sid, pred, oid, _known)) == state

    # --- grounding ------------------------------------------------------------------------------
    def _resolve_elements2(self, keys, ph):
        """The candidates of the abstract Element params ``keys`` of ``ph`` (the original's grounding tables,
        reference §3.10 steps 3-5): :func:`skiros2_common.core.grounding.candidate_tables`."""
        return grounding.candidate_tables(ph, keys, self)

    def ground_params(self, keys, ph, target=None, skill_type=""):
        """Grounds the abstract Element params ``keys`` with the first candidates (reference §3.10 step 6):
        :func:`skiros2_common.core.grounding.ground_first`. False when a key has no candidate."""
        return grounding.ground_first(keys, ph, target, self, skill_type)

    @staticmethod
    def abstract_element_keys(ph):
        """Keys of the params that grounding fills: not Optional, Element-typed, first value abstract."""
        return [k for k, p in ph.items() if p.dataTypeIs(Element) and p.paramType != ParamTypes.Optional
                and (p.value is None or p.value.getIdNumber() < 0)]
