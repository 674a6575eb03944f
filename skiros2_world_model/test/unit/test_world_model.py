"""Unit tests of the scene store (skiros2_world_model.core.world_model): no ROS master."""

import math
import threading

import pytest
import rdflib
from rdflib import Literal, URIRef

from skiros2_common.core.discrete_reasoner import DiscreteReasoner
from skiros2_common.core.world_element import Element
from skiros2_world_model.core.world_model import SCENE_ROOT, WorldModel, WorldModelError


@pytest.fixture
def onto(fresh_project_ontology):
    return fresh_project_ontology


@pytest.fixture
def wm(onto):
    w = WorldModel(onto)
    w.reset()
    return w


def product(label="box", weight=1.5, parent=SCENE_ROOT, etype="skiros:Product"):
    e = Element(etype, label)
    e.setProperty("skiros:Weight", weight)
    for axis in "XYZ":
        e.setProperty("skiros:Size" + axis, 0.1)
    e.setProperty("skiros:ContainerState", "Empty")
    if parent:
        e.addRelation(parent, "skiros:contain", "-1")
    return e


def state(w):
    """Everything observable of a store: elements (properties, relations) and the mirror triples."""
    elements = {}
    for i in w.ids():
        e = w.get_element(i)
        elements[i] = (e.type, e.label, {p.key: list(p.values) for p in e.properties},
                       sorted((r["src"], r["type"], r["dst"]) for r in e.getRelations()))
    return elements, set(w._ctx.triples((None, None, None)))


def sparql_ids(w, cls):
    return sorted(w.ontology.query(f"SELECT ?x WHERE {{ ?x a {cls} }}", context=w.context_id))


# --- reset and templates ---------------------------------------------------------------------------------------

def test_reset_makes_the_root_from_the_template(wm):
    root = wm.get_element(SCENE_ROOT)
    assert root.type == "skiros:Scene"
    assert root.label == "skiros:blank_scene"
    assert root.getProperty("skiros:FrameId").value == "map"
    assert root.getProperty("skiros:OrientationW").value == 1.0
    assert root.getProperty("skiros:Template").value == "skiros:blank_scene"
    assert root.getRelations(pred="skiros:hasTemplate")[0]["dst"] == "skiros:blank_scene"
    assert len(wm) == 1


def test_reset_with_an_unknown_template_makes_a_bare_scene(wm):
    wm.add_element(product())
    wm.reset("skiros:no_such_scene")
    assert wm.ids() == [SCENE_ROOT]
    assert wm.get_element(SCENE_ROOT).type == "skiros:Scene"


def test_template_element(wm):
    robot = wm.get_template_element("skiros:test_robot")
    assert robot.type == "cora:Robot"
    assert robot.label == "skiros:test_robot"
    assert robot.getProperty("skiros:Template").value == "skiros:test_robot"
    assert robot.getProperty("skiros:SkillMgr").value == "/test_robot"
    assert robot.hasRelation("-1", "skiros:hasA", "skiros:test_arm")
    assert robot.hasRelation("-1", "skiros:hasStartLocation", "skiros:unknown_location")
    arm = wm.get_template_element("test_arm")  # default prefix
    assert arm.hasRelation("skiros:test_robot", "skiros:hasA", "-1")
    with pytest.raises(WorldModelError, match="no individual named"):
        wm.get_template_element("skiros:nothing_like_this")


# --- add --------------------------------------------------------------------------------------------------------

def test_add_assigns_ids_and_keeps_free_numbers(wm):
    a = wm.add_element(product("a"))
    assert a.id == "skiros:Product-1"
    e = product("b")
    e.setUri(7)
    b = wm.add_element(e)
    assert b.id == "skiros:Product-7" and e.id == "skiros:Product-7"  # written back into the element
    starter = Element("skiros:Starter", "s", "skiros:Starter-7")  # number 7 is taken (numbers are global)
    s = wm.add_element(starter)
    assert s.id == "skiros:Starter-8"  # the number after the highest handed out
    ids = [wm.add_element(product(str(i))).id for i in range(3)]
    assert ids == ["skiros:Product-9", "skiros:Product-10", "skiros:Product-11"]


def test_add_stores_everything_and_mirrors_it(wm, onto):
    e = product("box")
    e.setProperty("skiros:FrameId", ["a", "b", "c"])  # multi-valued: all kept
    e.setProperty("skiros:Custom", {"k": [1, 2]})
    e.setProperty("skiros:Route", [[0, 1], [2, 3]])
    e.setProperty("skiros:Count", 3)
    e.setProperty("skiros:PublishTf", False)
    stored = wm.add_element(e, "tester")
    assert stored.getProperty("skiros:FrameId").values == ["a", "b", "c"]
    got = wm.get_element(stored.id)
    assert got.getProperty("skiros:Custom").value == {"k": [1, 2]}
    assert got.getProperty("skiros:Route").values == [[0, 1], [2, 3]]
    assert got.getProperty("skiros:Count").value == 3 and got.getProperty("skiros:Count").dataType() is int
    assert got.getProperty("skiros:PublishTf").value is False
    assert got.hasRelation("skiros:Scene-0", "skiros:contain", "-1")
    assert wm.get_element(SCENE_ROOT).hasRelation("-1", "skiros:contain", stored.id)
    # the mirror, seen through SPARQL over the whole graph
    assert sparql_ids(wm, "skiros:Product") == [stored.id]
    uri = onto.lightstring2uri(stored.id)
    frames = set(wm._ctx.objects(uri, onto.lightstring2uri("skiros:FrameId")))
    assert frames == {Literal(x, datatype=rdflib.XSD.string) for x in "abc"}
    custom = next(wm._ctx.objects(uri, onto.lightstring2uri("skiros:Custom")))
    assert custom.datatype == rdflib.RDF.JSON and str(custom) == '{"k": [1, 2]}'
    assert (onto.lightstring2uri(SCENE_ROOT), onto.lightstring2uri("skiros:contain"), uri) in wm._ctx


def test_returned_elements_are_copies(wm):
    stored = wm.add_element(product())
    stored.getProperty("skiros:Weight").setValue(99.0)
    stored.label = "changed"
    got = wm.get_element(stored.id)
    assert got.getProperty("skiros:Weight").value == 1.5 and got.label == "box"
    got.getProperty("skiros:Weight").setValue(42.0)
    assert wm.get_element(stored.id).getProperty("skiros:Weight").value == 1.5


@pytest.mark.parametrize("change, message", [
    (lambda e: setattr(e, "type", "skiros:NoSuchClass"), "unknown type 'skiros:NoSuchClass'"),
    (lambda e: e.addRelation("-1", "skiros:noSuchRelation", SCENE_ROOT), "unknown relation predicate"),
    (lambda e: e.addRelation("-1", "skiros:Weight", SCENE_ROOT), "is a datatype property, not a relation"),
    (lambda e: e.addRelation("-1", "skiros:contain", "skiros:Product-99"), "unknown object 'skiros:Product-99'"),
    (lambda e: e.addRelation("skiros:Product-99", "skiros:contain", "-1"), "unknown subject 'skiros:Product-99'"),
    (lambda e: e.addRelation(SCENE_ROOT, "skiros:contain", SCENE_ROOT), "does not involve the element"),
    (lambda e: e.setProperty("skiros:Thing", Element("skiros:Product")), "cannot be stored"),
    (lambda e: e.setProperty("nope:Thing", 1.0), "unknown prefix 'nope'"),
])
def test_add_refuses_bad_elements_and_changes_nothing(wm, change, message):
    wm.add_element(product("first"))
    before = state(wm)
    e = product("bad")
    change(e)
    with pytest.raises(WorldModelError, match=message):
        wm.add_element(e)
    assert state(wm) == before
    assert e.id == ""  # the id given for the attempt is taken back
    assert wm.add_element(product("next")).id == "skiros:Product-2"  # no number was consumed


def test_add_elements_is_all_or_nothing(wm):
    before = state(wm)
    bad = product("bad")
    bad.type = "skiros:Nope"
    with pytest.raises(WorldModelError):
        wm.add_elements([product("ok"), bad])
    assert state(wm) == before
    a, b = wm.add_elements([product("x"), product("y")])
    assert (a.id, b.id) == ("skiros:Product-1", "skiros:Product-2")


def test_relation_to_an_ontology_individual_is_allowed(wm):
    e = product("starter box")
    e.addRelation("-1", "skiros:partReference", "skiros:starter")
    stored = wm.add_element(e)
    assert wm.get_relations(stored.id, "skiros:partReference", "skiros:starter")


def test_template_property_adds_has_template(wm):
    e = wm.get_template_element("skiros:test_robot")
    e._relations = []
    e.addRelation(SCENE_ROOT, "skiros:contain", "-1")
    robot = wm.add_element(e)
    assert robot.hasRelation("-1", "skiros:hasTemplate", "skiros:test_robot")


# --- get, resolve, relations, recursive --------------------------------------------------------------------------

def test_get_unknown_id(wm):
    with pytest.raises(WorldModelError, match="unknown element id 'skiros:Product-5'"):
        wm.get_element("skiros:Product-5")


def test_resolve(wm):
    a = wm.add_element(product("a"))
    s = wm.add_element(product("s", etype="skiros:Starter"))
    b = wm.add_element(product("b", weight=2.0))
    loc = wm.add_element(Element("skiros:Location", "a"))
    assert [e.id for e in wm.resolve_elements(Element("skiros:Product"))] == [a.id, b.id, s.id]
    assert [e.id for e in wm.resolve_elements(Element("skiros:Starter"))] == [s.id]
    assert [e.id for e in wm.resolve_elements(Element("skiros:Product", "a"))] == [a.id]
    assert {e.id for e in wm.resolve_elements(Element("Unknown", "a"))} == {a.id, loc.id}
    t = Element("skiros:Product")
    t.setProperty("skiros:Weight", 2.0)
    assert [e.id for e in wm.resolve_elements(t)] == [b.id]
    t = Element("skiros:Manipulatable")
    t.setProperty("skiros:ContainerState", "")  # the key must exist
    assert len(wm.resolve_elements(t)) == 3
    t.setProperty("skiros:Missing", "")
    assert wm.resolve_elements(t) == []
    with pytest.raises(WorldModelError, match="unknown type"):
        wm.resolve_elements(Element("skiros:Nope"))


def test_get_relations(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    wm.set_relation(a.id, "skiros:hasA", b.id)
    assert wm.get_relations(a.id, "skiros:contain", b.id) == [{"src": a.id, "type": "skiros:contain", "dst": b.id}]
    # a super property matches its sub properties
    assert sorted(r["type"] for r in wm.get_relations(a.id, "skiros:spatiallyRelated", b.id)) == \
        ["skiros:contain", "skiros:hasA"]
    # wildcards: the matching ids are filled in
    assert {(r["src"], r["dst"]) for r in wm.get_relations(SCENE_ROOT, "skiros:sceneProperty", "")} == {
        (SCENE_ROOT, a.id)}
    assert {r["src"] for r in wm.get_relations("", "skiros:contain", b.id)} == {a.id}
    assert len(wm.get_relations("", "skiros:contain", "")) == 2
    assert wm.get_relations("-1", "skiros:contain", b.id) == []  # "-1" is not a wildcard
    assert wm.get_relations(b.id, "skiros:contain", a.id) == []
    with pytest.raises(WorldModelError, match="unknown relation predicate"):
        wm.get_relations(a.id, "skiros:noSuch", b.id)


def test_get_recursive(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    c = wm.add_element(product("c", parent=b.id))
    d = wm.add_element(product("d"))
    loc = wm.add_element(Element("skiros:Location", "l"))
    wm.set_relation(a.id, "skiros:hasA", loc.id)
    with pytest.raises(WorldModelError, match="cycle of spatial relations"):
        wm.set_relation(c.id, "skiros:contain", a.id)
    wm.set_relation(c.id, "skiros:hasStartLocation", a.id)  # a loop over scene properties that are not spatial
    ids = [e.id for e in wm.get_recursive(SCENE_ROOT)]
    assert ids == [SCENE_ROOT, a.id, b.id, c.id, loc.id, d.id]
    assert [e.id for e in wm.get_recursive(a.id, "skiros:contain")] == [a.id, b.id, c.id]
    assert [e.id for e in wm.get_recursive(SCENE_ROOT, "skiros:sceneProperty", "skiros:Location")] == [SCENE_ROOT]
    assert [e.id for e in wm.get_recursive(a.id, "skiros:sceneProperty", "skiros:Location")] == [a.id, loc.id]
    assert [e.id for e in wm.get_recursive(a.id, "skiros:skillProperty")] == [a.id]
    with pytest.raises(WorldModelError):
        wm.get_recursive("skiros:Product-77")


def test_reads_never_touch_the_graph(wm, monkeypatch):
    a = wm.add_element(product("a"))
    wm.add_element(product("b", parent=a.id))
    # warm the hierarchy caches the reads use, then forbid every triple access of the store
    wm.get_recursive(SCENE_ROOT)
    wm.resolve_elements(Element("skiros:Product", "a"))
    wm.get_relations(SCENE_ROOT, "skiros:sceneProperty", "")

    def no_scan(*args, **kwargs):
        raise AssertionError("the graph was read")

    monkeypatch.setattr(wm.ontology.graph.store, "triples", no_scan)
    assert wm.get_element(a.id).label == "a"
    assert len(wm.get_recursive(SCENE_ROOT)) == 3
    assert len(wm.resolve_elements(Element("skiros:Product"))) == 2
    assert len(wm.resolve_elements(Element("skiros:Product", "b"))) == 1
    assert len(wm.get_relations("", "skiros:contain", "")) == 2


# --- update, update_properties, remove, set_relation --------------------------------------------------------------

def test_update_element(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b"))
    e = wm.get_element(a.id)
    e.label = "renamed"
    e.type = "skiros:Starter"
    e.setProperty("skiros:Weight", [1.0, 2.0])
    e.removeProperty("skiros:ContainerState")
    e.removeRelation({"src": SCENE_ROOT, "type": "skiros:contain", "dst": "-1"})
    e.addRelation(b.id, "skiros:contain", "-1")
    e.addRelation("-1", "skiros:hasStartLocation", b.id)
    new = wm.update_element(e)
    assert new.label == "renamed" and new.type == "skiros:Starter"
    assert new.getProperty("skiros:Weight").values == [1.0, 2.0]
    assert not new.hasProperty("skiros:ContainerState")
    assert not wm.get_relations(SCENE_ROOT, "skiros:contain", a.id)
    assert wm.get_relations(b.id, "skiros:contain", a.id) and wm.get_relations(a.id, "skiros:hasStartLocation", b.id)
    assert [x.id for x in wm.resolve_elements(Element("skiros:Product", "renamed"))] == [a.id]
    assert wm.resolve_elements(Element("skiros:Product", "a")) == []
    assert sparql_ids(wm, "skiros:Starter") == [a.id]


def test_update_refused_changes_nothing(wm):
    a = wm.add_element(product("a"))
    before = state(wm)
    e = wm.get_element(a.id)
    e.label = "x"
    e.addRelation("-1", "skiros:contain", "skiros:Product-99")
    with pytest.raises(WorldModelError, match="unknown object"):
        wm.update_element(e)
    with pytest.raises(WorldModelError, match="unknown element id"):
        wm.update_element(Element("skiros:Product", "x", "skiros:Product-42"))
    assert state(wm) == before


def test_update_properties(wm):
    a = wm.add_element(product("a"))
    e = Element("skiros:Product", "a2", a.id)
    e.setProperty("skiros:Weight", 3.0)
    new = wm.update_properties(e)
    assert new.label == "a2" and new.getProperty("skiros:Weight").value == 3.0
    assert not new.hasProperty("skiros:SizeX")  # properties are replaced as a whole
    assert new.hasRelation(SCENE_ROOT, "skiros:contain", "-1")  # relations untouched


class PoseReasoner(DiscreteReasoner):
    def __init__(self):
        super().__init__()
        self.seen = []
        self.reject = False

    def parse(self, element, action):
        self.seen.append((action, element.id))
        return not self.reject

    def getAssociatedProperties(self):
        return ["skiros:PositionX"]

    def hasData(self, element, get_code):
        return False

    def getData(self, element, get_code):
        return None

    def setData(self, element, data, set_code):
        pass


def test_update_properties_of_one_reasoner(wm):
    r = PoseReasoner()
    wm.add_reasoner(r)
    e = product("a")
    e.setProperty("skiros:PositionX", 0.0)
    a = wm.add_element(e)
    e = Element("skiros:Product", "ignored", a.id)
    e.setProperty("skiros:PositionX", 5.0)
    e.setProperty("skiros:Weight", 9.0)
    new = wm.update_properties(e, "r", "PoseReasoner")
    assert new.getProperty("skiros:PositionX").value == 5.0
    assert new.getProperty("skiros:Weight").value == 1.5 and new.label == "a"
    with pytest.raises(WorldModelError, match="no reasoner named"):
        wm.update_properties(e, "r", "NoSuchReasoner")


def test_reasoners_parse_and_may_reject(wm):
    r = PoseReasoner()
    wm.add_reasoner(r)
    assert r._wmi is wm
    a = wm.add_element(product("a"))
    wm.update_element(wm.get_element(a.id))
    wm.remove_element(a.id)
    assert r.seen == [("add", "skiros:Product-1"), ("update", a.id), ("remove", a.id)]
    r.reject = True
    before = state(wm)
    with pytest.raises(WorldModelError, match="reasoner PoseReasoner rejected the add"):
        wm.add_element(product("b"))
    assert state(wm) == before


def test_remove_element(wm, onto):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    wm.set_relation(b.id, "skiros:hasStartLocation", a.id)
    removed = wm.remove_element(a.id)
    assert removed.id == a.id and removed.label == "a"
    assert wm.ids() == [SCENE_ROOT, b.id]
    assert wm.get_element(b.id).getRelations() == []
    assert not wm.get_element(SCENE_ROOT).getRelations(pred="skiros:contain")
    assert not list(wm._ctx.triples((onto.lightstring2uri(a.id), None, None)))
    assert not list(wm._ctx.triples((None, None, onto.lightstring2uri(a.id))))
    assert wm.add_element(product("c")).id != a.id  # an id is not reused right after its element was removed
    with pytest.raises(WorldModelError, match="unknown element id"):
        wm.remove_element("skiros:Product-99")


def test_remove_recursive(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    c = wm.add_element(Element("skiros:Location", "l"))
    wm.set_relation(b.id, "skiros:hasA", c.id)
    d = wm.add_element(product("d"))
    removed = wm.remove_recursive(a.id, "x", "skiros:sceneProperty", "skiros:Product")
    assert [e.id for e in removed] == [a.id, b.id]
    assert wm.ids() == [SCENE_ROOT, c.id, d.id]  # the Location is not a Product: kept


def test_set_relation(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b"))
    assert wm.set_relation(a.id, "skiros:hasA", b.id) is True
    assert wm.set_relation(a.id, "skiros:hasA", b.id) is False  # already there
    assert wm.get_element(b.id).hasRelation(a.id, "skiros:hasA", "-1")
    assert wm.set_relation(a.id, "skiros:hasA", b.id, False) is True
    assert not wm.get_relations(a.id, "skiros:hasA", b.id)
    before = state(wm)
    for args, message in [((a.id, "skiros:hasA", "skiros:Product-50"), "unknown element id"),
                          (("skiros:Product-50", "skiros:hasA", b.id), "unknown element id"),
                          ((a.id, "skiros:nope", b.id), "unknown relation predicate")]:
        with pytest.raises(WorldModelError, match=message):
            wm.set_relation(*args)
    assert state(wm) == before


def test_listeners_see_relations_then_the_operation(wm):
    events = []
    wm.add_listener(lambda action, elements, relation, author: events.append(
        (action, [e.id for e in elements], relation, author)))
    a = wm.add_element(product("a"), "me")
    assert events == [("add", [], {"src": SCENE_ROOT, "type": "skiros:contain", "dst": a.id}, "me"),
                      ("add", [a.id], None, "me")]
    events.clear()
    wm.update_properties(wm.get_element(a.id), "me")
    assert events == [("update", [a.id], None, "me")]
    events.clear()
    wm.remove_recursive(a.id, "me")
    assert events[-1] == ("remove_recursive", [a.id], None, "me")
    assert ("remove", [], {"src": SCENE_ROOT, "type": "skiros:contain", "dst": a.id}, "me") in events
    events.clear()
    wm.reset()
    assert events == [("reset", [], None, "")]


# --- load and save ------------------------------------------------------------------------------------------------

def test_save_and_load_round_trip(wm, tmp_path):
    a = wm.add_element(product("a \"quoted\" ü"))
    e = product("b", parent=a.id)
    e.setProperty("skiros:FrameId", ["x", "y"])
    e.setProperty("skiros:Data", {"nested": {"n": 1}})
    e.setProperty("skiros:Count", 7)
    e.setProperty("skiros:PublishTf", True)
    e.setProperty("skiros:VelocityX", float("nan"))
    e.addRelation("-1", "skiros:partReference", "skiros:starter")
    wm.add_element(e)
    path = tmp_path / "sub" / "scene.turtle"
    wm.save(path)
    before = state(wm)[0]
    wm.reset()
    assert wm.load(path) == 3
    after = state(wm)[0]
    nan_b = after["skiros:Product-2"][2].pop("skiros:VelocityX")
    before["skiros:Product-2"][2].pop("skiros:VelocityX")
    assert math.isnan(nan_b[0])
    assert {k: (t, lbl, {p: sorted(map(str, v)) for p, v in props.items()}, rels)
            for k, (t, lbl, props, rels) in after.items()} == \
        {k: (t, lbl, {p: sorted(map(str, v)) for p, v in props.items()}, rels)
         for k, (t, lbl, props, rels) in before.items()}
    assert wm.add_element(product("c")).id == "skiros:Product-3"  # loaded numbers are taken


def test_load_refuses_bad_files_and_changes_nothing(wm, tmp_path):
    wm.add_element(product("a"))
    before = state(wm)
    bad = tmp_path / "bad.turtle"
    bad.write_text("@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .\n"
                   "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n\n"
                   "skiros:Product-1 a owl:NamedIndividual , skiros:Product ;\n"
                   "    skiros:Weight 1.0 \n"
                   "skiros:Product-2 a owl:NamedIndividual .\n")
    with pytest.raises(WorldModelError) as info:
        wm.load(bad)
    assert str(bad) in str(info.value) and "line 6" in str(info.value)
    unknown = tmp_path / "unknown.turtle"
    unknown.write_text("@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .\n"
                       "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                       "skiros:Thing-1 a owl:NamedIndividual , skiros:NoSuchClass .\n")
    with pytest.raises(WorldModelError, match="unknown type"):
        wm.load(unknown)
    with pytest.raises(WorldModelError, match="no such file"):
        wm.load(tmp_path / "missing.turtle")
    assert state(wm) == before


def test_load_reads_upstream_style_scenes(wm, tmp_path):
    scene = tmp_path / "up.turtle"
    scene.write_text("""@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
skiros:Scene-0 a owl:NamedIndividual, skiros:Scene ; rdfs:label "" ;
    skiros:FrameId "map"^^xsd:string ; skiros:contain skiros:LargeBox-3 .
skiros:LargeBox-3 a owl:NamedIndividual, skiros:LargeBox ; rdfs:label "box" ;
    skiros:PositionX "0.5"^^xsd:float ; skiros:Weight 2 ; skiros:partReference skiros:starter .
""")
    assert wm.load(scene) == 2
    box = wm.get_element("skiros:LargeBox-3")
    assert box.getProperty("skiros:PositionX").value == 0.5
    assert box.hasRelation(SCENE_ROOT, "skiros:contain", "-1")
    assert wm.add_element(product()).id == "skiros:Product-4"  # after the highest number of the file


def test_label_id_contexts(onto):
    memory = WorldModel(onto, "memory", label_ids=True)
    a = memory.add_element(Element("skiros:Product", "cup"))
    b = memory.add_element(Element("skiros:Product", "cup"))
    c = memory.add_element(Element("skiros:Product"))
    assert (a.id, b.id, c.id) == ("skiros:cup", "skiros:cup_1", "skiros:unknown")
    assert (URIRef(onto.lightstring2uri("skiros:cup")), rdflib.RDF.type, onto.lightstring2uri("skiros:Product")) in \
        onto.context("memory")


# --- concurrency ---------------------------------------------------------------------------------------------------

def test_concurrent_writers_get_unique_ids(wm):
    results, errors = [], []

    def work(n):
        try:
            for i in range(50):
                e = wm.add_element(product(f"{n}-{i}"))
                results.append(e.id)
                if i % 3 == 0:
                    wm.update_properties(wm.get_element(e.id))
                if i % 5 == 0:
                    wm.remove_element(e.id)
                    results.remove(e.id)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(n,)) for n in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(set(results)) == len(results) == 160
    assert set(wm.ids()) == set(results) | {SCENE_ROOT}
    assert len(sparql_ids(wm, "skiros:Product")) == 160
