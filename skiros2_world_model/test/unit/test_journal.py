"""Unit tests of the world-model journal (skiros2_world_model.core.journal): no ROS master.

A "crash" is a Journal that is never closed: its files are read back by a fresh Ontology, WorldModel and Journal,
as a respawned server does.
"""

import json
import os

import pytest
from rdflib import RDF, RDFS, URIRef

from skiros2_common.core.world_element import Element
from skiros2_world_model.core.journal import Journal, JournalError, journal_key, ontology_record
from skiros2_world_model.core.ontology import Ontology
from skiros2_world_model.core.world_model import SCENE_ROOT, WorldModel, WorldModelError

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
    """A respawned server's view: fresh stores, the journal's files replayed. Returns (onto, scene, report)."""
    onto, wm = fresh_store()
    journal = Journal(directory, key)
    report = journal.resume(wm, onto)
    return onto, wm, report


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
    assert j2.records >= 9 and j2.ok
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
    segments = sorted(int(p.split(".")[-2]) for p in os.listdir(tmp_path) if p.endswith(".jsonl"))
    meta = Journal.read_meta(journal.snapshot_path)
    previous = Journal.read_meta(journal.previous_snapshot_path)
    assert meta["contexts"]["scene"]["elements"] == 24
    # only what the last two snapshots need is kept: the segments from the previous snapshot's on
    assert segments == list(range(previous["segment"], meta["segment"] + 1))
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
    assert snapshot(wm2) == expected and j2.ok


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
    closed_at = Journal.read_meta(journal.snapshot_path)["segment"]
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".jsonl") and int(p.split(".")[-2]) >= closed_at]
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


@pytest.mark.parametrize("fsync", [True, False])
def test_fsync_option_syncs_every_record(tmp_path, monkeypatch, fsync):
    synced, real = [], os.fdatasync
    monkeypatch.setattr(os, "fdatasync", lambda fd: (synced.append(fd), real(fd)))
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, fsync=fsync)
    journal.attach(wm)
    a = wm.add_element(product("a"))
    wm.set_relation(SCENE_ROOT, "skiros:hasA", a.id)
    wm.remove_element(a.id)
    assert len(synced) == (3 if fsync else 0)  # one disk sync per acknowledged change, before it is applied
    _, wm2, _ = resume(tmp_path)
    assert snapshot(wm2) == snapshot(wm)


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
    assert current.cleanup_others() >= 1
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
    assert snapshot(wm2) == snapshot(wm) and len(j2.failed) == 2
    assert os.path.isdir(j2.kept_at) and "not applied" in j2.summary()  # what was lost, and where the files are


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


# --- damaged files: never discard, restore what can be restored, say what was lost ------------------------------

def _two_snapshots(tmp_path):
    """A journal with a current and a previous snapshot and records after both. Returns (journal, state)."""
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, compact_every=0)
    journal.attach(wm)  # the first snapshot
    some_changes(wm)
    journal.compact(wait=True)  # the second: the first becomes the previous one
    wm.add_element(product("after both"))
    return journal, snapshot(wm)


def _truncate(path):
    size = os.path.getsize(path)
    with open(path, "r+b") as f:
        f.truncate(size // 2)


def _flip_a_byte(path):
    with open(path, "r+b") as f:
        f.seek(os.path.getsize(path) * 2 // 3)
        byte = f.read(1)
        f.seek(-1, os.SEEK_CUR)
        f.write(bytes([byte[0] ^ 0x20]))


def _garble_header(path):
    with open(path, "r+b") as f:
        f.write(b"# garbage")


DAMAGES = {
    "emptied": lambda p: open(p, "w").close(),
    "truncated": _truncate,
    "header garbled": _garble_header,
    "a byte flipped": _flip_a_byte,
    "not text": lambda p: open(p, "wb").write(b"\xff\xfe\x00binary"),
    "a directory": lambda p: (os.unlink(p), os.mkdir(p)),
}


@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_snapshot_is_kept_aside_and_the_previous_one_restores_everything(tmp_path, damage):
    journal, expected = _two_snapshots(tmp_path)
    journal.wait_for_snapshots()
    damaged_copy = open(journal.snapshot_path, "rb").read() if damage != "a directory" else None
    DAMAGES[damage](journal.snapshot_path)
    _, wm2, report = resume(tmp_path)
    assert snapshot(wm2) == expected  # the previous snapshot and every record since: nothing lost
    assert report.snapshot == journal.previous_snapshot_path and report.damaged and not report.failed
    assert "NOT restored" in report.summary() and report.kept_at in report.summary()
    kept = os.listdir(report.kept_at)
    assert any(name.endswith(".snapshot.prev.turtle") for name in kept) and "README.txt" in kept
    if damaged_copy is not None:  # the damaged file itself is kept, not overwritten
        assert open(os.path.join(report.kept_at, os.path.basename(journal.snapshot_path)), "rb").read() != b"" or \
            damage == "emptied"


def test_without_a_readable_snapshot_the_journal_alone_is_replayed_and_the_loss_reported(tmp_path):
    _, wm = fresh_store()
    early = wm.add_element(product("only in the first snapshot"))
    journal = Journal(tmp_path, KEY, compact_every=0)
    journal.attach(wm)
    later = wm.add_element(product("in the journal"))
    inside = wm.add_element(product("inside the early one", parent=early.id))
    journal.compact(wait=True)
    for path in (journal.snapshot_path, journal.previous_snapshot_path):
        _truncate(path)
    _, wm2, report = resume(tmp_path)
    assert report.snapshot is None and len(report.damaged) == 2
    assert wm2.has_element(later.id)  # what the journal holds is restored
    assert not wm2.has_element(early.id)  # what only the snapshots held is lost, and said so:
    assert any(inside.id in f or "add" in f for f in report.failed)
    assert os.path.isdir(report.kept_at) and len([n for n in os.listdir(report.kept_at) if n.endswith(".turtle")]) == 2


def test_a_crash_between_the_snapshot_renames_loses_nothing(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY, compact_every=4)
    journal.attach(wm)
    for i in range(30):  # several compactions, records beyond the last one
        wm.add_element(product(f"p{i}"))
    journal.wait_for_snapshots()
    expected = snapshot(wm)
    os.replace(journal.snapshot_path, journal.previous_snapshot_path)  # killed after the first rename
    leftover = tmp_path / f".{KEY}.half.tmp"
    leftover.write_text("# skiros2-wm-snapshot {")  # and a temporary file of the next snapshot, half written
    _, wm2, report = resume(tmp_path)
    assert snapshot(wm2) == expected and report.ok


def test_memory_contexts_are_journaled_like_the_scene(tmp_path):
    onto, wm = fresh_store()
    database = WorldModel(onto, "database", label_ids=True)
    journal = Journal(tmp_path, KEY, compact_every=3)
    journal.attach({"scene": wm, "database": database})
    cup = database.add_element(Element("skiros:Product", "cup"))
    e = database.get_element(cup.id)
    e.setProperty("skiros:Weight", 0.25)
    database.update_properties(e)
    late = WorldModel(onto, "late", label_ids=True)  # a context created after the start
    journal.attach_context(late)
    late.add_element(Element("skiros:Location", "shelf"))
    wm.add_element(product("scene element"))
    for i in range(4):
        database.add_element(Element("skiros:Product", f"item{i}"))
    expected = {ctx: snapshot(store) for ctx, store in (("scene", wm), ("database", database), ("late", late))}
    journal.wait_for_snapshots()
    onto2, wm2 = fresh_store()
    made = {}
    report = Journal(tmp_path, KEY).resume(wm2, onto2, lambda ctx: made.setdefault(
        ctx, WorldModel(onto2, ctx, label_ids=True)))
    assert report.ok, report.summary()
    assert {"scene": snapshot(wm2), **{c: snapshot(m) for c, m in made.items()}} == expected
    assert made["database"].get_element(cup.id).getProperty("skiros:Weight").value == 0.25


def test_an_unusable_folder_is_refused_at_once(tmp_path):
    (tmp_path / "a_file").write_text("")
    with pytest.raises(JournalError, match="cannot be written"):
        Journal(tmp_path / "a_file" / "journal", KEY)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full to make writes fail")
def test_a_change_the_journal_cannot_write_is_refused(tmp_path):
    _, wm = fresh_store()
    journal = Journal(tmp_path, KEY)
    journal.attach(wm)
    kept = wm.add_element(product("before"))
    for n in range(1, 4):  # the next three segments are a full disk (one per change below)
        os.symlink("/dev/full", journal._segment_path(journal._segment + n))
    journal.compact(wait=True)
    before = snapshot(wm)
    for change in (lambda: wm.add_element(product("lost")), lambda: wm.remove_element(kept.id),
                   lambda: wm.set_relation(kept.id, "skiros:hasStartLocation", SCENE_ROOT)):
        with pytest.raises(WorldModelError, match="could not be journaled"):
            change()
        assert snapshot(wm) == before  # refused: nothing changed, nothing acknowledged that would not survive
    after = wm.add_element(product("after"))  # the journal goes on in a new segment once it can write again
    _, wm2, report = resume(tmp_path)
    assert wm2.has_element(after.id) and wm2.has_element(kept.id) and len(wm2) == len(wm)
