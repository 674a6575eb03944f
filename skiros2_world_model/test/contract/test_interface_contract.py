"""The world-model interface's contract (the original's ``WorldModelInterface`` API), run in-process and through a
real server (see conftest.py): reads, writes and their refusals, relations, templates, contexts, ontology, lock,
monitor."""

import math
import threading

import pytest

from skiros2_common.core.world_element import Element
from skiros2_world_model.core.world_model_abstract_interface import WmException

ROOT = "skiros:Scene-0"


def product(label, weight=1.0, parent=ROOT):
    e = Element("skiros:Product", label)
    e.setProperty("skiros:Weight", weight)
    if parent:
        e.addRelation(parent, "skiros:contain", "-1")
    return e


def location(label, parent=ROOT):
    e = Element("skiros:Location", label)
    if parent:
        e.addRelation(parent, "skiros:contain", "-1")
    return e


def _with_property(e, key, value):
    e.setProperty(key, value)
    return e


# --- elements -----------------------------------------------------------------------------------------------

def test_add_writes_the_id_back_and_get_answers_what_was_stored(wmi):
    e = product("cup", 0.3)
    e.setProperty("skiros:FrameId", ["a", "b"])
    e.setProperty("skiros:Data", {"k": [1, 2]})
    added = wmi.add_element(e)
    assert added is e and e.id.startswith("skiros:Product-")
    got = wmi.get_element(e.id)
    assert got.label == "cup" and got.getProperty("skiros:Weight").value == 0.3
    assert sorted(got.getProperty("skiros:FrameId").values) == ["a", "b"]
    assert got.getProperty("skiros:Data").value == {"k": [1, 2]}
    assert got.hasRelation(ROOT, "skiros:contain", "-1")
    got.setProperty("skiros:Weight", 9.0)  # a copy: the store is not changed through it
    assert wmi.get_element(e.id).getProperty("skiros:Weight").value == 0.3


def test_add_elements_with_local_relations_adds_the_related_ones_too(wmi):
    box = location("box")
    cup = product("cup", parent="")
    box.addRelation("-1", "skiros:contain", cup)  # an Element not in the world model yet
    wmi.add_element(box)
    assert cup.id and wmi.get_element(cup.id).hasRelation(box.id, "skiros:contain", "-1")


@pytest.mark.parametrize("call", [
    lambda w: w.get_element("skiros:Product-999999"),
    lambda w: w.update_element(Element("skiros:Product", "x", "skiros:Product-999999")),
    lambda w: w.update_element_properties(Element("skiros:Product", "x", "skiros:Product-999999")),
    lambda w: w.remove_element("skiros:Product-999999"),
    lambda w: w.add_element(Element("skiros:NoSuchClass", "x")),
    lambda w: w.add_element(_with_property(product("bad key"), "skiros:has space", 1.0)),
])
def test_refused_requests_raise_wm_exception_with_the_servers_reason(wmi, call):
    with pytest.raises(WmException) as info:
        call(wmi)
    assert info.value.server_message or str(info.value)


@pytest.mark.parametrize("write", ["update_element", "update_element_properties"])
def test_a_refused_write_raises_and_changes_nothing(wmi, write):
    e = wmi.add_element(product("p"))
    bad = wmi.get_element(e.id)
    bad.setProperty("skiros:PositionX", math.nan)  # a pose must be finite
    with pytest.raises(WmException, match="finite"):
        getattr(wmi, write)(bad)
    assert not wmi.get_element(e.id).hasProperty("skiros:PositionX")


def test_update_replaces_properties_and_relations(wmi):
    a, b = wmi.add_element(location("a")), wmi.add_element(location("b"))
    cup = wmi.add_element(product("cup", parent=a.id))
    e = wmi.get_element(cup.id)
    e.label = "mug"
    e.setProperty("skiros:Weight", 2.0)
    e.removeRelation({"src": a.id, "type": "skiros:contain", "dst": "-1"})
    e.addRelation(b.id, "skiros:contain", "-1")
    assert wmi.update_element(e) == cup.id
    got = wmi.get_element(cup.id)
    assert got.label == "mug" and got.getProperty("skiros:Weight").value == 2.0
    assert not wmi.get_relations(a.id, "skiros:contain", cup.id) and wmi.get_relations(b.id, "skiros:contain", cup.id)
    p = Element("skiros:Product", "renamed", cup.id)
    p.setProperty("skiros:Weight", 5.0)
    wmi.update_element_properties(p)
    got = wmi.get_element(cup.id)
    assert got.label == "renamed" and got.getProperty("skiros:Weight").value == 5.0
    assert wmi.get_relations(b.id, "skiros:contain", cup.id)  # relations untouched


def test_remove_plain_and_recursive(wmi):
    box = wmi.add_element(location("box"))
    cup = wmi.add_element(product("cup", parent=box.id))
    other = wmi.add_element(product("other"))
    assert wmi.remove_element(other, recursive=False) == 1 and other.id == ""
    assert wmi.remove_element(box.id) == 1
    for gone in (box.id, cup.id):
        with pytest.raises(WmException):
            wmi.get_element(gone)


def test_resolve_by_type_label_and_properties(wmi):
    a = wmi.add_element(product("a", 1.0))
    b = wmi.add_element(product("b", 2.0))
    s = Element("skiros:Starter", "s")
    s.addRelation(ROOT, "skiros:contain", "-1")
    wmi.add_element(s)
    assert {e.id for e in wmi.resolve_elements(Element("skiros:Product"))} == {a.id, b.id, s.id}  # sub-classes
    assert [e.id for e in wmi.resolve_elements(Element("skiros:Product", "b"))] == [b.id]
    heavy = Element("skiros:Product")
    heavy.setProperty("skiros:Weight", 2.0)
    assert [e.id for e in wmi.resolve_elements(heavy)] == [b.id]
    assert wmi.resolve_element(Element("skiros:Product", "nothing")) is None


# --- relations ----------------------------------------------------------------------------------------------

def test_relations_with_wildcards_and_sub_properties(wmi):
    box = wmi.add_element(location("box"))
    cup = wmi.add_element(product("cup", parent=box.id))
    assert wmi.get_relations(box.id, "skiros:contain", cup.id) == [{"src": box.id, "type": "skiros:contain",
                                                                    "dst": cup.id}]
    # sub-properties: contain is a skiros:spatiallyRelated relation
    assert {r["type"] for r in wmi.get_relations(box.id, "skiros:spatiallyRelated", cup.id)} == {"skiros:contain"}
    assert {r["dst"] for r in wmi.get_relations(box.id, "skiros:contain", "")} == {cup.id}
    assert {r["src"] for r in wmi.get_relations("", "skiros:contain", cup.id)} == {box.id}
    wmi.set_relation(box.id, "skiros:contain", cup.id, False)
    assert wmi.get_relations(box.id, "skiros:contain", cup.id) == []


def test_check_relation_concrete_and_abstract(wmi):
    box = wmi.add_element(location("box"))
    cup = wmi.add_element(product("cup", parent=box.id))
    assert wmi.check_relation(box, "skiros:contain", cup, True, False)
    assert wmi.check_relation(box, "skiros:spatiallyRelated", cup, True, False)
    assert not wmi.check_relation(cup, "skiros:contain", box, True, False)
    # abstract: between templates of the ontology (skirosExtra: large_box_test_starter partReference starter)
    t_box = Element("skiros:LargeBox", "skiros:large_box_test_starter")
    t_starter = Element("skiros:Starter", "skiros:starter")
    assert wmi.check_relation(t_box, "skiros:partReference", t_starter, True, True)
    assert not wmi.check_relation(t_starter, "skiros:partReference", t_box, True, True)


# --- templates, contexts ------------------------------------------------------------------------------------

def test_instanciate_a_template_recursively(wmi):
    robot = wmi.instanciate("skiros:test_robot", recursive=True,
                            relations=[{"src": ROOT, "type": "skiros:contain", "dst": "-1"}])
    assert robot.type == "cora:Robot" and robot.id
    parts = {r["dst"] for r in wmi.get_relations(robot.id, "skiros:hasA", "")}
    assert parts and all(wmi.get_element(p).hasProperty("skiros:Template") for p in parts)
    assert wmi.get_template_element("skiros:test_robot").getProperty("skiros:Template").value == "skiros:test_robot"


def test_memory_contexts(wmi):
    context = f"db{threading.get_ident() % 10000}x{id(wmi) % 997}"
    cup = wmi.add_element(product("known cup", parent=""), context_id=context)
    assert cup.id == "skiros:known_cup"
    assert wmi.get_element(cup.id, context_id=context).label == "known cup"
    in_scene = wmi.add_element(product("scene cup"))
    found = {e.id for e in wmi.resolve_elements(Element("skiros:Product"), context_id="")}
    assert {cup.id, in_scene.id} <= found
    assert cup.id not in {e.id for e in wmi.resolve_elements(Element("skiros:Product"))}


# --- ontology, lock, monitor --------------------------------------------------------------------------------

def test_ontology_queries_and_classes(wmi):
    assert "skiros:Starter" in wmi.get_sub_classes("skiros:Product")
    assert "skiros:contain" in wmi.get_sub_properties("skiros:spatiallyRelated")
    assert wmi.add_class("skiros:ContractGadget", "skiros:Product")
    assert "skiros:ContractGadget" in wmi.get_sub_classes("skiros:Product")
    g = Element("skiros:ContractGadget", "g")
    g.addRelation(ROOT, "skiros:contain", "-1")
    wmi.add_element(g)
    assert wmi.query_ontology("SELECT ?x WHERE { ?x a skiros:ContractGadget }") == [g.id]
    with pytest.raises(WmException, match="UPDATE refused"):
        wmi.query_ontology("DELETE WHERE { ?s ?p ?o }")


def test_lock_and_unlock(wmi):
    assert wmi.lock() and wmi.lock()  # renewed, no deadlock
    assert wmi.unlock()
    assert not wmi.unlock()  # already unlocked


def test_monitor_callback_sees_the_changes(wmi):
    from skiros2_common.testing import wait_for

    seen = []
    wmi.set_monitor_cb(lambda msg: seen.append((msg.action, [e.id for e in msg.elements])))
    try:
        subscriber = getattr(wmi._hub, "_subscriber", None)
        if subscriber is not None:  # ROS: the subscription must be connected before the first change
            from skiros2_common.ros.graph import wait_for_subscription

            assert wait_for_subscription(subscriber, "/wm", 10.0)
        cup = wmi.add_element(product("watched"))
        wmi.remove_element(cup.id, recursive=False)
        assert wait_for(lambda: ("remove", [cup.id]) in seen, 10.0), seen
        assert ("add", [cup.id]) in seen
    finally:
        wmi.set_monitor_cb(None)
