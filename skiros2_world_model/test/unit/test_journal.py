"""Unit tests of the world-model journal (skiros2_world_model.core.journal): no ROS master.

A "crash" is a Journal that is never closed: its files are read back by a fresh Ontology, WorldModel and Journal,
as a respawned server does.
"""

import json
import os

import pytest
from rdflib import RDF, RDFS, URIRef

from skiros2_common.core.world_element import Element
from skiros2_world_model.core.journal import Journal, journal_key, ontology_record
from skiros2_world_model.core.ontology import Ontology
from skiros2_world_model.core.world_model import SCENE_ROOT, WorldModel

OWL_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "..", "skiros2", "skiros2", "owl")
KEY = "wm--run1"


def fresh_store():
    onto = Ontology()
    onto.load_directory(OWL_DIR)
    onto.refresh_hierarchy()
    wm = WorldModel(onto)
    wm.reset()
    return onto, wm


def product(label, parent=SCENE_ROOT):
    e = Element("skiros:Product", label)
    e.setProperty("skiros:Weight", 1.5)
    e.setProperty("skiros:FrameId", ["a", "b"])
    e.setProperty("skiros:Data", {"k": 1})
    e.addRelation(parent, "skiros:contain", "-1")
    return e


def snapshot(wm):
    result = {}
    for i in wm.ids():
        e = wm.get_element(i)
        result[i] = (e.type, e.label, {p.key: (p.dataType().__name__, sorted(map(str, p.values)))
                                       for p in e.properties},
                     sorted((r["src"], r["type"], r["dst"]) for r in e.getRelations()))
    return result


def resume(directory, key=KEY):
    onto, wm = fresh_store()
    journal = Journal(directory, key)
    journal.resume(wm, onto)
    return onto, wm, journal


def some_changes(wm):
    a = wm.add_element(product("a"))
    b = wm.add_element(product("b", parent=a.id))
    c = wm.add_element(product("c"))
    e = wm.get_element(b.id)
    e.label = "b2"
    e.setProperty("skiros:Weight", 2.5)
    wm.update_element(e)
    p = Element("skiros:Product", "c-renamed", c.id)
    p.setProperty("skiros:Weight", 7.0)
    wm.update_properties(p)
    wm.set_relation(a.id, "skiros:hasA", c.id)
    wm.set_relation(SCENE_ROOT, "skiros:contain", c.id, False)
    d = wm.add_element(product("d"))
    wm.remove_element(d.id)
    return a, b, c


def test_every_change_survives_a_crash(tmp_path):
    onto, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    some_changes(wm)
    expected = snapshot(wm)
    assert journal.has_state() and not journal.is_closed()
    # no close(): the process was killed
    _, wm2, j2 = resume(tmp_path)
    assert snapshot(wm2) == expected
    assert j2.replayed >= 9 and j2.replay_errors == 0
    # the resumed store hands out the same next id as the original would
    assert wm2.add_element(product("e")).id == wm.add_element(product("e")).id


def test_records_are_flushed_before_the_call_returns(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    a = wm.add_element(product("a"))
    (segment,) = [p for p in os.listdir(tmp_path) if p.endswith(".jsonl")]
    with open(tmp_path / segment) as f:  # another reader sees the record already
        records = [json.loads(line) for line in f]
    assert records[-1]["op"] == "add" and records[-1]["e"]["id"] == a.id


def test_compaction(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, compact_every=5)
    journal.attach(wm)
    for i in range(23):
        wm.add_element(product(f"p{i}"))
    journal.compact(wait=True)  # let the background writer finish
    expected = snapshot(wm)
    segments = sorted(p for p in os.listdir(tmp_path) if p.endswith(".jsonl"))
    assert len(segments) == 1  # the older segments were deleted once their snapshot was written
    meta = Journal.read_meta(journal.snapshot_path)
    assert meta["elements"] == 24 and meta["segment"] == int(segments[0].split(".")[-2])
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == expected


def test_snapshot_then_more_records(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, compact_every=3)
    journal.attach(wm)
    some_changes(wm)
    wm.add_element(product("late"))
    journal.wait_for_snapshots()   # as after a crash: nothing writes while the next process reads
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm)


def test_torn_last_line_is_skipped(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    wm.add_element(product("a"))
    expected = snapshot(wm)
    (segment,) = [p for p in os.listdir(tmp_path) if p.endswith(".jsonl")]
    with open(tmp_path / segment, "a") as f:
        f.write('{"op": "add", "e": {"id": "skiros:Prod')  # killed in the middle of a write
    _, wm2, j2 = resume(tmp_path)
    assert snapshot(wm2) == expected and j2.replay_errors == 0


def test_reset_and_load_compact(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    wm.add_element(product("a"))
    scene = tmp_path / "scene.turtle"
    wm.save(scene)
    wm.reset()
    wm.add_element(product("b"))
    wm.load(scene)
    wm.add_element(product("c"))
    journal.compact(wait=True)
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm)
    assert [e.label for e in wm2.resolve_elements(Element("skiros:Product"))] == ["a", "c"]


def test_clean_close_and_resume_rules(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    wm.add_element(product("a"))
    journal.close(clean=True)
    assert journal.is_closed()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".jsonl")]
    # a closed state still holds the scene (persistent servers resume it)
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm)
    # a close that keeps the state for a respawn is not "closed"
    _, wm3 = fresh_store()
    j3 = Journal(tmp_path, "wm--run2")
    j3.attach(wm3)
    wm3.add_element(product("x"))
    j3.close(clean=False)
    assert not j3.is_closed()


def test_empty_properties_survive_compaction(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    e = product("a")
    e.setProperty("skiros:LinkedToFrameId", None)  # a str property without values
    e._properties["skiros:PositionX"] = type(e.getProperty("skiros:Weight"))("skiros:PositionX", float)
    a = wm.add_element(e)
    journal.compact(wait=True)
    _, wm2, _ = resume(tmp_path)
    got = wm2.get_element(a.id)
    assert got.hasProperty("skiros:LinkedToFrameId") and got.getProperty("skiros:PositionX").dataType() is float


def test_ontology_changes_are_replayed_first(tmp_path):
    onto, wm = fresh_store()
    journal = Journal(tmp_path, KEY, compact_every=2)
    journal.attach(wm)
    skill = URIRef("http://rvmi.aau.dk/ontologies/skiros.owl#MySkill")
    sub_class = (True, skill, RDFS.subClassOf, onto.lightstring2uri("skiros:Skill"))
    with wm.lock:
        onto.add_triples([(skill, RDF.type, onto.lightstring2uri("owl:Class")), sub_class[1:]], "learned")
        wm.ontology_changed()
        journal.record_ontology(ontology_record("learned", [(True, skill, RDF.type, onto.lightstring2uri(
            "owl:Class")), sub_class]))
    for i in range(3):  # compactions carry the ontology records in the snapshot
        wm.add_element(Element("skiros:MySkill", f"s{i}"))
    journal.wait_for_snapshots()
    onto2, wm2, _ = resume(tmp_path)
    assert "skiros:MySkill" in onto2.sub_classes("skiros:Skill")
    assert len(wm2.resolve_elements(Element("skiros:Skill"))) == 3


def test_fsync_option(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, fsync=True)
    journal.attach(wm)
    wm.add_element(product("a"))
    _, wm2, _ = resume(tmp_path)
    assert len(wm2) == 2


def test_keys_and_cleanup(tmp_path):
    assert journal_key("/wm", "0a1b-2c", False) == "wm--0a1b-2c"
    assert journal_key("/robot/wm", "x y", False) == "robot.wm--x_y"
    assert journal_key("/wm", "whatever", True) == "wm--persistent"
    _, wm = fresh_store()
    old = Journal(tmp_path, "wm--old")
    old.attach(wm)
    old.close(clean=True)
    _, wm = fresh_store()
    persistent = Journal(tmp_path, "wm--persistent")
    persistent.attach(wm)
    persistent.close(clean=True)
    _, wm = fresh_store()
    running = Journal(tmp_path, "wm--other-running")
    running.attach(wm)  # not closed, recent: maybe another live server
    current = Journal(tmp_path, KEY)
    assert current.cleanup_others() == 1
    names = sorted(os.listdir(tmp_path))
    assert not any(n.startswith("wm--old.") for n in names)
    assert any(n.startswith("wm--persistent.") for n in names)
    assert any(n.startswith("wm--other-running.") for n in names)


def test_replay_skips_bad_records(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    wm.add_element(product("a"))
    (segment,) = [p for p in os.listdir(tmp_path) if p.endswith(".jsonl")]
    with open(tmp_path / segment, "a") as f:
        f.write(json.dumps({"op": "props", "id": "skiros:Product-77", "label": "x", "p": {}}) + "\n")
        f.write("not json\n")
    wm.add_element(product("b"))
    _, wm2, j2 = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm) and j2.replay_errors == 2


@pytest.mark.parametrize("fsync", [False, True])
def test_many_records(tmp_path, fsync):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, fsync=fsync, compact_every=50)
    journal.attach(wm)
    for i in range(120):
        e = wm.add_element(product(f"p{i}"))
        if i % 2:
            wm.remove_element(e.id)
    journal.wait_for_snapshots()   # as after a crash: nothing writes while the next process reads
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm)
