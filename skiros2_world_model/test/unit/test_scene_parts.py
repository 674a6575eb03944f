"""Unit tests of the parts of the scene store on their own (no ROS master): the index with its mirror, the name
cache, the record JSON form, the file checks and journal replay. The store as a whole is tested in
test_world_model.py and test_store_validation.py."""

import pytest

from skiros2_world_model.core.element_validation import ElementValidator
from skiros2_world_model.core.errors import WorldModelError
from skiros2_world_model.core.id_numbers import IdNumbers
from skiros2_world_model.core.journal_replay import replay_record
from skiros2_world_model.core.scene_file import check_file_acyclic
from skiros2_world_model.core.scene_index import SceneIndex
from skiros2_world_model.core.scene_names import SceneNames
from skiros2_world_model.core.scene_records import SceneRecord, props_from_json, props_json, stored_property

SPATIAL = frozenset({"skiros:contain", "skiros:hasA"})


@pytest.fixture
def onto(project_ontology):
    return project_ontology


@pytest.fixture
def index(onto):
    i = SceneIndex(onto, "parts")
    yield i
    i.clear()


def _record(index, eid, etype="skiros:Product", label="box", weight=1.0):
    rec = SceneRecord(eid, etype, label, {"skiros:Weight": stored_property("skiros:Weight", float, [weight])})
    rec.triples = index.mirror.triples(eid, etype, label, rec.props)
    return rec


def test_the_index_and_its_mirror_change_together(index, onto):
    uri = onto.lightstring2uri
    index.add(_record(index, "skiros:Product-1"))
    index.add(_record(index, "skiros:Product-2", label="cup"))
    assert index.link("skiros:Product-1", "skiros:contain", "skiros:Product-2")
    assert not index.link("skiros:Product-1", "skiros:contain", "skiros:Product-2")  # already there
    triple = (uri("skiros:Product-1"), uri("skiros:contain"), uri("skiros:Product-2"))
    assert triple in index.mirror.ctx
    assert index.relation_triples("", ["skiros:contain"], "skiros:Product-2") == [
        ("skiros:Product-1", "skiros:contain", "skiros:Product-2")]
    assert index.matching(["skiros:Product"], "cup", []) == ["skiros:Product-2"]
    assert index.preorder("skiros:Product-1", None, None) == ["skiros:Product-1", "skiros:Product-2"]
    index.replace(index.records["skiros:Product-2"], _record(index, "skiros:Product-2", label="mug", weight=2.0))
    assert index.matching(None, "cup", []) == [] and index.matching(None, "mug", []) == ["skiros:Product-2"]
    assert len(list(index.mirror.ctx.triples((uri("skiros:Product-2"), uri("skiros:Weight"), None)))) == 1
    assert index.unlink(*triple_ids(triple, onto))
    assert triple not in index.mirror.ctx and not index.out and not index.inc and not index.by_pred
    index.remove(index.records["skiros:Product-2"])
    assert not list(index.mirror.ctx.triples((uri("skiros:Product-2"), None, None)))
    assert "skiros:Product-2" not in index.names.names
    index.clear()
    assert not index.records and not list(index.mirror.ctx.triples((None, None, None)))


def triple_ids(triple, onto):
    return tuple(onto.uri2lightstring(t) for t in triple)


def test_an_unknown_id_is_an_error_that_names_the_context(index):
    with pytest.raises(WorldModelError, match="unknown element id 'skiros:Product-9'.*'parts'"):
        index.record("skiros:Product-9")


def test_the_name_cache_is_bounded_and_keeps_the_uris_of_ids(onto, monkeypatch):
    import skiros2_world_model.core.scene_names as scene_names
    monkeypatch.setattr(scene_names, "_NAME_CACHE_SIZE", 10)
    ids = {"skiros:Product-1"}
    names = SceneNames(onto, ids)
    names.remember("skiros:Product-1", "skiros:Product-1")
    kept = names.known_uri("skiros:Product-1")
    for i in range(50):
        names.remember(f":Thing{i}", f"skiros:Thing{i}")
        names.known_uri(f"skiros:Thing{i}")
        assert len(names.names) <= 10 + 2
    assert names.known_uri("skiros:Product-1") is kept
    assert names.canon(":Product") == "skiros:Product"
    with pytest.raises(WorldModelError, match="is not a name"):
        names.canon("  ")
    assert names.safe_canon("  ") is None


def test_the_json_form_of_properties_round_trips():
    props = {"skiros:Weight": stored_property("skiros:Weight", float, [1.5]),
             "skiros:Data": stored_property("skiros:Data", dict, [{"a": [1, 2]}]),
             "skiros:Empty": stored_property("skiros:Empty", str, [])}
    again = props_from_json(props_json(props))
    assert {k: (p.dataType(), p.values) for k, p in again.items()} == {
        k: (p.dataType(), p.values) for k, p in props.items()}


@pytest.mark.parametrize("relations, error", [
    ([("a", "skiros:contain", "a")], "a is spatially related to itself"),
    ([("a", "skiros:contain", "b"), ("b", "skiros:hasA", "c"), ("c", "skiros:contain", "a")], "form a cycle"),
])
def test_spatial_cycles_in_a_file_are_refused(relations, error):
    with pytest.raises(WorldModelError, match=error):
        check_file_acyclic(relations, SPATIAL, "f.turtle")


def test_a_spatial_tree_and_other_relations_in_a_file_are_accepted():
    check_file_acyclic([("a", "skiros:contain", "b"), ("a", "skiros:contain", "c"), ("b", "skiros:hasA", "d"),
                        ("d", "skiros:near", "a")], SPATIAL, "f.turtle")


def test_replay_restores_records_and_reports_relations_to_lost_elements(index, onto):
    check, ids = ElementValidator(onto, index), IdNumbers()
    no_reset = lambda *a: pytest.fail("not a reset")  # noqa: E731
    entry = {"op": "add", "e": {"id": "skiros:Product-3", "type": "skiros:Product", "label": "box",
                                "p": {"skiros:Weight": ["float", [2.0]]},
                                "r": [["skiros:Product-3", "skiros:contain", "skiros:Product-8"]]}}
    lost = replay_record(entry, index, check, ids, no_reset, no_reset)
    assert lost == ["relation skiros:Product-3 skiros:contain skiros:Product-8: skiros:Product-8 is unknown"]
    assert index.records["skiros:Product-3"].props["skiros:Weight"].values == [2.0] and not ids.is_free(3)
    assert (onto.lightstring2uri("skiros:Product-3"), None, None) in index.mirror.ctx
    replay_record({"op": "remove", "ids": ["skiros:Product-3"]}, index, check, ids, no_reset, no_reset)
    assert not index.records and ids.is_free(3)
    with pytest.raises(WorldModelError, match="unknown journal record"):
        replay_record({"op": "rename"}, index, check, ids, no_reset, no_reset)
