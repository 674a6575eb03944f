"""Nothing the scene store accepts can make the scene unreadable (issue 8, classes 2 and 8): every name is a valid
IRI, every value can be written as Turtle and read back unchanged, spatial relations form no cycle, poses are
finite, a scene file has its root. Each class is tested with several members; a property-based test checks that
whatever is accepted survives a save/load round trip and a journal snapshot."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skiros2_common.core.world_element import Element
from skiros2_world_model.core.journal import Journal
from skiros2_world_model.core.world_model import SCENE_ROOT, WorldModel, WorldModelError


@pytest.fixture(scope="module")
def onto(project_ontology):
    return project_ontology


@pytest.fixture
def wm(onto):
    w = WorldModel(onto, "validation")
    w.reset()
    yield w
    w._clear()


def product(label="p", parent=SCENE_ROOT):
    e = Element("skiros:Product", label)
    e.addRelation(parent, "skiros:contain", "-1")
    return e


def observable(w):
    return {i: (e.type, e.label, {p.key: (p.dataType(), list(p.values)) for p in e.properties},
                sorted((r["src"], r["type"], r["dst"]) for r in e.getRelations()))
            for i in w.ids() for e in [w.get_element(i)]}


BAD_NAMES = ["skiros:has space", "skiros:a<b", 'skiros:quote"d', "skiros:{x}", "skiros:pipe|", "skiros:caret^",
             "skiros:back`tick", "skiros:back\\slash", "skiros:new\nline", "skiros:t\tab", "skiros:nul\x00",
             "skiros:" + "x" * 3000, "http://example.org/a b", "<http://example.org/x y>", "skiros:\ud800"]


@pytest.mark.parametrize("bad", BAD_NAMES)
def test_names_that_are_no_iri_are_refused_everywhere(wm, bad):
    before = observable(wm)
    a = wm.add_element(product("a"))
    before = observable(wm)
    attempts = {
        "property key": lambda: wm.add_element(_with_property(bad)),
        "type": lambda: wm.add_element(Element(bad, "x")),
        "predicate": lambda: wm.set_relation(a.id, bad, SCENE_ROOT),
        "relation object": lambda: wm.set_relation(a.id, "skiros:hasA", bad),
        "id": lambda: wm.get_element(bad),
        "update property": lambda: wm.update_properties(_with_property(bad, a.id)),
    }
    for what, attempt in attempts.items():
        with pytest.raises(WorldModelError):
            attempt()
        assert observable(wm) == before, what


def _with_property(key, eid=""):
    e = product("k")
    if eid:
        e._id = eid
    e.setProperty(key, 1.0)
    return e


@pytest.mark.parametrize("value", ["\ud800", "a\udfffb", ["ok", "\ud834"], {"k": "\udc00"}, "x" * (1 << 20 + 1)])
def test_values_that_cannot_be_written_are_refused(wm, value):
    before = observable(wm)
    e = product("v")
    e.setProperty("skiros:Note", value)
    with pytest.raises(WorldModelError, match="cannot be stored"):
        wm.add_element(e)
    assert observable(wm) == before


@pytest.mark.parametrize("label", ["\ud800", "bad \udfff label"])
def test_labels_that_cannot_be_written_are_refused(wm, label):
    with pytest.raises(WorldModelError, match="label"):
        wm.add_element(product(label))


@pytest.mark.parametrize("key", ["skiros:PositionX", "skiros:PositionZ", "skiros:OrientationW", "skiros:SizeY"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_poses_are_refused(wm, key, value):
    e = product("pose")
    e.setProperty(key, value)
    with pytest.raises(WorldModelError, match="finite"):
        wm.add_element(e)
    a = wm.add_element(product("ok"))
    e = wm.get_element(a.id)
    e.setProperty(key, value)
    with pytest.raises(WorldModelError, match="finite"):
        wm.update_properties(e)


def test_spatial_cycles_are_refused(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    c = wm.add_element(product("c", parent=b.id))
    before = observable(wm)
    attempts = [
        lambda: wm.set_relation(a.id, "skiros:contain", a.id),            # contains itself
        lambda: wm.set_relation(c.id, "skiros:contain", a.id),            # a loop of three
        lambda: wm.set_relation(c.id, "skiros:hasA", a.id),               # through another spatial relation
        lambda: wm.set_relation(b.id, "skiros:contain", SCENE_ROOT),      # the root below its own child
    ]
    for attempt in attempts:
        with pytest.raises(WorldModelError, match="itself|cycle"):
            attempt()
    e = wm.get_element(a.id)  # an update that closes the loop
    e.addRelation(c.id, "skiros:contain", "-1")
    with pytest.raises(WorldModelError, match="cycle"):
        wm.update_element(e)
    e = product("self")
    e.addRelation("-1", "skiros:contain", "-1")
    with pytest.raises(WorldModelError, match="itself"):
        wm.add_element(e)
    assert observable(wm) == before
    # moving an element elsewhere in one update is no cycle: its old parent relation goes in the same change
    e = wm.get_element(b.id)
    e.removeRelation({"src": a.id, "type": "skiros:contain", "dst": "-1"})
    e.addRelation(SCENE_ROOT, "skiros:contain", "-1")
    wm.update_element(e)
    wm.set_relation(c.id, "skiros:contain", a.id)  # a is no longer above c
    assert wm.get_relations(c.id, "skiros:contain", a.id)


def test_scene_root_cannot_be_removed(wm):
    for attempt in (lambda: wm.remove_element(SCENE_ROOT), lambda: wm.remove_recursive(SCENE_ROOT)):
        with pytest.raises(WorldModelError, match="root"):
            attempt()
    assert SCENE_ROOT in wm


@pytest.mark.parametrize("text", [
    "",  # empty
    "@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .\n@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
    "skiros:Product-1 a owl:NamedIndividual, skiros:Product .\n",  # individuals but no root
    "# only a comment\n",
])
def test_scene_files_without_root_are_refused(wm, tmp_path, text):
    wm.add_element(product("kept"))
    before = observable(wm)
    path = tmp_path / "noroot.turtle"
    path.write_text(text)
    with pytest.raises(WorldModelError, match="no skiros:Scene-0"):
        wm.load(path)
    assert observable(wm) == before


@pytest.mark.parametrize("text, why", [
    ("skiros:Scene-0 skiros:contain skiros:Scene-0 .", "itself"),
    ("skiros:Scene-0 skiros:contain skiros:Product-1 . skiros:Product-1 skiros:contain skiros:Scene-0 .", "cycle"),
    ("skiros:Product-1 skiros:PositionX \"NaN\"^^xsd:double .", "finite"),
])
def test_scene_files_with_cycles_or_bad_poses_are_refused(wm, tmp_path, text, why):
    head = ("@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .\n"
            "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
            "skiros:Scene-0 a owl:NamedIndividual, skiros:Scene .\n"
            "skiros:Product-1 a owl:NamedIndividual, skiros:Product .\n")
    path = tmp_path / "bad.turtle"
    path.write_text(head + text + "\n")
    with pytest.raises(WorldModelError, match=why):
        wm.load(path)


# --- whatever is accepted can be written and read back ---------------------------------------------------------

_text = st.text(st.characters(codec="utf-8"), max_size=30) | st.text(max_size=8)  # the second may hold surrogates
_values = (st.lists(_text, min_size=1, max_size=3) | st.lists(st.floats(allow_nan=False), min_size=1, max_size=3)
           | st.lists(st.integers(-2**70, 2**70), min_size=1, max_size=3) | st.lists(st.booleans(), min_size=1,
                                                                                       max_size=2)
           | st.lists(st.dictionaries(_text, _text | st.integers(), max_size=3), min_size=1, max_size=2))
_keys = st.text(st.characters(codec="utf-8"), min_size=1, max_size=12).map(lambda t: "skiros:" + t) | st.sampled_from(
    ["skiros:Note", "skiros:Weight", "skiros:FrameId", "http://example.org/k#x", "skiros:PositionX"])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(label=_text, props=st.dictionaries(_keys, _values, max_size=4))
def test_accepted_elements_survive_save_load_and_a_journal_snapshot(onto, tmp_path, label, props):
    wm, again = WorldModel(onto, "roundtrip"), WorldModel(onto, "roundtrip2")
    wm.reset()
    try:
        e = product(label)
        for key, values in props.items():
            e.setProperty(key, values)
        try:
            wm.add_element(e)
        except WorldModelError:
            return  # refused with a reason: fine; what matters is what is accepted
        expected = observable(wm)
        path = tmp_path / "rt.turtle"
        wm.save(path)
        wm.load(path)
        assert _comparable(observable(wm)) == _comparable(expected)
        journal = Journal(tmp_path / "journal", "wm--rt")
        journal.attach(wm)
        journal.close(clean=False)
        report = Journal(tmp_path / "journal", "wm--rt").resume(again, onto)
        assert report.ok, report.summary()
        assert _comparable(observable(again)) == _comparable(expected)
    finally:
        wm._clear()
        again._clear()


def _comparable(obs):
    """Values as sets (RDF keeps no order between the values of one property, nor duplicates)."""
    return {i: (t, label, {k: (dt, sorted(set(map(repr, vs)))) for k, (dt, vs) in props.items()}, rels)
            for i, (t, label, props, rels) in obs.items()}
