"""Unit tests of the world model client parts that need no server: the monitor-driven cache, the grounding
join, error-text parsing, prefixes. Monitor messages are made by hand; no ROS master."""

import logging

import pytest

import skiros2_common.ros.utils as utils
import skiros2_common.tools.logger as log
import skiros2_msgs.msg as msgs
from skiros2_common.core.params import ParamHandler, ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_world_model.ros.ontology_interface import OntologyInterface, server_message
from skiros2_world_model.ros.world_model_interface import (
    SceneCache,
    WorldModelInterface,
    clone_element,
)


# --- helpers -------------------------------------------------------------------------------------
def element(eid, etype="skiros:Product", label="", props=None, rels=()):
    e = Element(etype, label, eid)
    for k, v in (props or {}).items():
        e.setProperty(k, v)
    for s, p, o in rels:
        e.addRelation(s, p, o)
    return e


class Chain:
    """Makes WmMonitor messages with a proper snapshot chain."""

    def __init__(self):
        self.n = 0
        self.last = ""

    def msg(self, action, elements=(), relation=None, prev=None):
        self.n += 1
        sid = f"snap{self.n}"
        m = msgs.WmMonitor(prev_snapshot_id=self.last if prev is None else prev, snapshot_id=sid, author="test",
                           action=action, elements=[utils.element2msg(e) for e in elements],
                           relation=[utils.makeRelationMsg(*relation)] if relation else [])
        self.last = sid
        return m


@pytest.fixture
def scene():
    """A cache in step with a chain that holds Scene-0 -contain-> Product-1."""
    cache, chain = SceneCache(), Chain()
    root = element("skiros:Scene-0", "skiros:Scene", "root", rels=[("-1", "skiros:contain", "skiros:Product-1")])
    cup = element("skiros:Product-1", label="cup", props={"skiros:Weight": 0.3},
                  rels=[("skiros:Scene-0", "skiros:contain", "-1")])
    cache.on_monitor(chain.msg("add", [root, cup]))
    return cache, chain


# --- error texts and prefixes ---------------------------------------------------------------------
def test_server_message_is_extracted_from_rospy_error_text():
    text = "service [/wm/get] responded with an error: b\"error processing request: unknown id 'skiros:X-9'\""
    assert server_message(text) == "unknown id 'skiros:X-9'"
    assert server_message("service [/wm/get] responded with an error: b'service cannot process request: bad'") == "bad"
    assert server_message("transport error completing service call: connection closed") is None
    assert server_message("service [/wm/get] unavailable") is None


def test_prefixes():
    oi = OntologyInterface.__new__(OntologyInterface)
    oi._def_prefix = "skiros"
    assert oi.add_prefix("Product") == "skiros:Product"
    assert oi.add_prefix(":Product") == "skiros:Product"
    assert oi.add_prefix("cora:Robot") == "cora:Robot"
    assert oi.add_prefix("http://rvmi.aau.dk/ontologies/skiros.owl#Product") == \
        "<http://rvmi.aau.dk/ontologies/skiros.owl#Product>"
    oi.set_default_prefix("turtlebot")
    assert oi.add_prefix("Foo") == "turtlebot:Foo"
    assert oi.remove_prefix("skiros:Product") == "Product"
    assert oi.remove_prefix("<http://rvmi.aau.dk/ontologies/skiros.owl#Product>") == "Product"


# --- copies ---------------------------------------------------------------------------------------
def test_clone_shares_nothing_mutable():
    e = element("skiros:Product-1", label="cup", props={"skiros:Weight": 0.3, "skiros:Meta": {"a": [1]}},
                rels=[("-1", "skiros:contain", "skiros:Part-2")])
    c = clone_element(e)
    c.setProperty("skiros:Weight", 9.0)
    c.getProperty("skiros:Meta").value["a"].append(2)
    assert e.getProperty("skiros:Meta").value == {"a": [1]}
    c.addRelation("-1", "skiros:hasA", "skiros:Part-3")
    c.label = "mug"
    assert e.getProperty("skiros:Weight").value == 0.3
    assert e.label == "cup"
    assert len(e.getRelations()) == 1
    assert c.id == e.id and c.getProperty("skiros:Weight").value == 9.0


# --- cache coherence -------------------------------------------------------------------------------
def test_add_then_get_returns_independent_copies(scene):
    cache, _ = scene
    a = cache.get("skiros:Product-1")
    assert a.label == "cup" and a.getProperty("skiros:Weight").value == 0.3
    a.setProperty("skiros:Weight", 5.0)
    assert cache.get("skiros:Product-1").getProperty("skiros:Weight").value == 0.3
    assert cache.get("skiros:Nothing-7") is None


def test_update_replaces_and_remove_drops_element_and_neighbour(scene):
    cache, chain = scene
    cup = element("skiros:Product-1", label="mug", props={"skiros:Weight": 0.5},
                  rels=[("skiros:Scene-0", "skiros:contain", "-1")])
    cache.on_monitor(chain.msg("update", [cup]))
    assert cache.get("skiros:Product-1").label == "mug"
    assert "skiros:Scene-0" in cache  # unchanged relations: the neighbour stays
    cache.on_monitor(chain.msg("remove", [cup]))
    assert cache.get("skiros:Product-1") is None
    assert "skiros:Scene-0" not in cache  # its relation list changed


def test_update_with_new_relation_drops_neighbour_that_does_not_show_it(scene):
    cache, chain = scene
    box = element("skiros:LargeBox-2", "skiros:LargeBox", "box", rels=[("skiros:Scene-0", "skiros:contain", "-1")])
    cache.on_monitor(chain.msg("add", [box]))
    assert "skiros:LargeBox-2" in cache and "skiros:Scene-0" not in cache  # Scene-0 lacks the new contain
    cup = element("skiros:Product-1", label="cup", rels=[("skiros:Scene-0", "skiros:contain", "-1"),
                                                           ("skiros:LargeBox-2", "skiros:contain", "-1")])
    cache.on_monitor(chain.msg("update", [cup]))
    assert "skiros:LargeBox-2" not in cache and "skiros:Product-1" in cache


def test_relation_messages_invalidate_the_ends_that_do_not_show_the_change(scene):
    cache, chain = scene
    # a relation both cached ends already show: nothing dropped
    cache.on_monitor(chain.msg("add", relation=("skiros:Scene-0", "skiros:contain", "skiros:Product-1")))
    assert "skiros:Scene-0" in cache and "skiros:Product-1" in cache
    cache.on_monitor(chain.msg("remove", relation=("skiros:Scene-0", "skiros:contain", "skiros:Product-1")))
    assert "skiros:Scene-0" not in cache and "skiros:Product-1" not in cache


def test_gap_in_the_snapshot_chain_clears_the_cache(scene):
    cache, chain = scene
    other = element("skiros:Product-5", label="x")
    cache.on_monitor(chain.msg("add", [other], prev="some-snapshot-never-seen"))
    assert len(cache) == 1 and "skiros:Product-5" in cache and cache.clear_count >= 1
    assert cache.last_snapshot_id == chain.last


def test_reset_clears_the_cache(scene):
    cache, chain = scene
    cache.on_monitor(chain.msg("reset"))
    assert len(cache) == 0


def test_remove_recursive_drops_descendants(scene):
    cache, chain = scene
    box = element("skiros:LargeBox-2", "skiros:LargeBox", "box",
                  rels=[("skiros:Scene-0", "skiros:contain", "-1"), ("-1", "skiros:contain", "skiros:Part-3")])
    part = element("skiros:Part-3", "skiros:Part", "p", rels=[("skiros:LargeBox-2", "skiros:contain", "-1")])
    cache.on_monitor(chain.msg("add", [box, part]))
    assert "skiros:Part-3" in cache
    cache.on_monitor(chain.msg("remove_recursive", [box]))
    assert "skiros:Part-3" not in cache and "skiros:LargeBox-2" not in cache
    assert "skiros:Product-1" in cache


def test_store_only_in_step_with_the_cache(scene):
    cache, chain = scene
    fetched = element("skiros:Product-9", label="fetched")
    assert not cache.store([fetched], "an-older-or-newer-snapshot")
    assert "skiros:Product-9" not in cache
    assert cache.store([fetched], chain.last)
    assert cache.get("skiros:Product-9").label == "fetched"


def test_own_changes_are_read_from_the_server_until_the_cache_catches_up(scene):
    cache, chain = scene
    cache.invalidate(["skiros:Product-1"])
    assert cache.get("skiros:Product-1") is None
    # an older message about it arrives: still not answered from the cache
    cache.on_monitor(chain.msg("update", [element("skiros:Product-1", label="old")]))
    assert cache.get("skiros:Product-1") is None
    assert cache.store([element("skiros:Product-1", label="mine")], chain.last)
    assert cache.get("skiros:Product-1").label == "mine"


def test_forget_snapshot_refuses_server_answers_until_next_message(scene):
    cache, chain = scene
    cache.clear(forget_snapshot=True)
    assert not cache.store([element("skiros:Product-1")], chain.last)
    cache.on_monitor(chain.msg("update", [element("skiros:Product-1", label="again")]))
    assert cache.get("skiros:Product-1").label == "again"


def test_warm_cache_get_decodes_once_and_hands_out_copies(scene):
    """The message is decoded on the first get only (its speed: bench/bench_world_model.py); callers get copies."""
    cache, chain = scene
    props = {f"skiros:P{i}": float(i) for i in range(15)}
    cache.on_monitor(chain.msg("update", [element("skiros:Product-1", label="cup", props=props,
                                                  rels=[("skiros:Scene-0", "skiros:contain", "-1")])]))
    first = cache.get("skiros:Product-1")
    decoded = cache._elements["skiros:Product-1"]
    first.setProperty("skiros:P0", 99.0)
    again = cache.get("skiros:Product-1")
    assert cache._elements["skiros:Product-1"] is decoded          # not decoded again
    assert again is not first and again.getProperty("skiros:P0").value == 0.0
    assert again.getProperty("skiros:P14").value == 14.0 and again.label == "cup"


# --- the original grounding API (an adapter over skiros2_common.core.grounding) ----------------------------
class StubWmi(WorldModelInterface):
    """Only resolve_elements and the relation check come from a table (no server)."""

    def __init__(self, candidates, relations):
        self._candidates = candidates
        self._relations = relations
        self._cache = None

    def resolve_elements(self, template, context_id="scene"):
        return list(self._candidates.get(template.type, []))

    def _get_relations(self, subj, pred, obj, known):
        return [{"src": subj, "type": pred, "dst": obj}] if (subj, pred, obj) in self._relations else []


def _params(**templates):
    ph = ParamHandler()
    for key, (template, kind) in templates.items():
        ph.addParam(key, template, kind)
    return ph


def test_resolve_elements2_couples_params_of_a_relation_and_keeps_others_apart(caplog):
    r1, r2 = element("cora:Robot-1", "cora:Robot"), element("cora:Robot-2", "cora:Robot")
    g3, g4 = element("rparts:GripperEffector-3", "rparts:GripperEffector"), \
        element("rparts:GripperEffector-4", "rparts:GripperEffector")
    o5 = element("skiros:Product-5")
    wmi = StubWmi({"cora:Robot": [r1, r2], "rparts:GripperEffector": [g3, g4], "skiros:Product": [o5]},
                  {("cora:Robot-2", "skiros:hasA", "rparts:GripperEffector-4")})
    robot = Element("cora:Robot")
    gripper = Element("rparts:GripperEffector")
    gripper.addRelation("Robot", "skiros:hasA", "-1")   # what ConditionRelation.setDesiredState writes
    ph = _params(Robot=(robot, ParamTypes.Inferred), Gripper=(gripper, ParamTypes.Inferred),
                 Object=(Element("skiros:Product"), ParamTypes.Required))
    matches = wmi._resolve_elements2(["Robot", "Gripper", "Object"], ph)
    assert set(matches) == {("Robot", "Gripper"), "Object"}
    assert [(a.id, b.id) for a, b in matches[("Robot", "Gripper")]] == [("cora:Robot-2", "rparts:GripperEffector-4")]
    assert [e.id for e in matches["Object"]] == ["skiros:Product-5"]

    target = _params(Robot=(Element("cora:Robot"), ParamTypes.Inferred),
                     Gripper=(Element("rparts:GripperEffector"), ParamTypes.Inferred),
                     Object=(Element("skiros:Product"), ParamTypes.Required))
    assert wmi.ground_params(["Robot", "Gripper", "Object"], ph, target, "skiros:Pick")
    assert target["Robot"].value.id == "cora:Robot-2" and target["Gripper"].value.id == "rparts:GripperEffector-4"
    assert target["Object"].value.id == "skiros:Product-5"


def test_resolve_elements2_with_concrete_partner_and_failure_message(caplog):
    r1 = element("cora:Robot-1", "cora:Robot")
    g3 = element("rparts:GripperEffector-3", "rparts:GripperEffector")
    wmi = StubWmi({"rparts:GripperEffector": [g3]}, set())
    gripper = Element("rparts:GripperEffector")
    gripper.addRelation("Robot", "skiros:hasA", "-1")
    ph = _params(Robot=(r1, ParamTypes.Required), Gripper=(gripper, ParamTypes.Inferred))
    matches = wmi._resolve_elements2(["Gripper"], ph)
    assert matches == {("Robot", "Gripper"): []}
    caplog.set_level(logging.DEBUG, logger=log.LOGGER_NAME)
    assert not wmi.ground_params(["Gripper"], ph)
    assert any("Can t autoparametrize param Robot, Gripper" in r.getMessage() for r in caplog.records)
    assert ph["Gripper"].value.id == ""   # nothing specified on failure

    wmi._relations = {("cora:Robot-1", "skiros:hasA", "rparts:GripperEffector-3")}
    assert wmi.ground_params(["Gripper"], ph)
    assert ph["Gripper"].value.id == "rparts:GripperEffector-3" and ph["Robot"].value is r1


def test_resolve_elements2_negative_relation_state():
    r1 = element("cora:Robot-1", "cora:Robot")
    g3, g4 = element("rparts:GripperEffector-3", "rparts:GripperEffector"), \
        element("rparts:GripperEffector-4", "rparts:GripperEffector")
    wmi = StubWmi({"rparts:GripperEffector": [g3, g4]}, {("cora:Robot-1", "skiros:hasA", "rparts:GripperEffector-3")})
    gripper = Element("rparts:GripperEffector")
    gripper.addRelation("Robot", "skiros:hasA", "-1", False)
    ph = _params(Robot=(r1, ParamTypes.Required), Gripper=(gripper, ParamTypes.Inferred))
    matches = wmi._resolve_elements2(["Gripper"], ph)
    assert [b.id for _, b in matches[("Robot", "Gripper")]] == ["rparts:GripperEffector-4"]
